# docs/: every relative link and #anchor of the documentation resolves, and the README stays a
# front door (under 250 lines). Plain python3, no build; a second test proves the check catches
# broken links.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs_links
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py ${CMAKE_SOURCE_DIR})
add_test(NAME docs_links_check_catches_breakage
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_links_test.py)
set_tests_properties(docs_links docs_links_check_catches_breakage PROPERTIES TIMEOUT 60 LABELS docs)
