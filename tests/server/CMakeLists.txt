# Socket-free unit tests of the server core: routing, static-file paths, protocol parsing,
# frame headers, scheduling, metrics, options, admission.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
file(GLOB SSS_SERVER_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(server_unit_tests ${SSS_SERVER_UNIT_TESTS})
target_link_libraries(server_unit_tests PRIVATE sss_server sssd_app sss_motion_fidelity sss_codec sss_test_glb sss_test_hdr GTest::gtest_main Boost::boost
                      Threads::Threads nlohmann_json::nlohmann_json)
sss_add_gtests(server_unit_tests server_unit 1500)
