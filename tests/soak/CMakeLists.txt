# sss-soak (sss_soak.cpp): a long run of 8 sessions against its own sssd, watching RSS and file
# descriptors. CI runs a 2-minute soak (ctest label "soak"); run it longer by hand:
#   build/bin/sss-soak --minutes 30 --json soak.json
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_executable(sss-soak sss_soak.cpp ${CMAKE_SOURCE_DIR}/tests/integration/clients.cpp
               ${CMAKE_SOURCE_DIR}/tests/integration/sssd_process.cpp
               ${CMAKE_SOURCE_DIR}/server/frame_header.cpp)
target_include_directories(sss-soak PRIVATE ${CMAKE_SOURCE_DIR}/server
                           ${CMAKE_SOURCE_DIR}/tests/integration)
target_compile_definitions(sss-soak PRIVATE SSSD_PATH="$<TARGET_FILE:sssd>"
                           BOOST_BEAST_USE_STD_STRING_VIEW)
# GTest: sssd_process.cpp reports a bad exit of the server with ADD_FAILURE (no test main here).
target_link_libraries(sss-soak PRIVATE Boost::boost Threads::Threads nlohmann_json::nlohmann_json GTest::gtest)
add_dependencies(sss-soak sssd)
add_test(NAME soak_short COMMAND sss-soak --minutes 2 --warmup 30 --sample 2
         --json ${CMAKE_BINARY_DIR}/test-output/soak_short.json)
set_tests_properties(soak_short PROPERTIES LABELS soak TIMEOUT 300
                     ENVIRONMENT "${SSS_TEST_ENV}")
