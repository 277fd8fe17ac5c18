# Integration tests: the real build/bin/sssd on a free port, driven by Beast WebSocket and
# HTTP clients. Frames are small (160x90 .. 640x360) so the suite stays fast on lavapipe.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
file(GLOB SSS_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)

# The Beast clients and the sssd child process, shared by this suite and sss-soak (tests/soak):
# compiled once, at -O0 like the suites' own code (clients.cpp is one of the slowest files of
# the build: Beast's HTTP and WebSocket streams).
add_library(sss_test_clients STATIC clients.cpp sssd_process.cpp
            ${CMAKE_SOURCE_DIR}/server/stream/frame_header.cpp)
target_include_directories(sss_test_clients PUBLIC ${CMAKE_SOURCE_DIR}/server
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sss_test_clients PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW
                           PRIVATE SSSD_PATH="$<TARGET_FILE:sssd>")
target_compile_options(sss_test_clients PRIVATE -O0)
target_link_libraries(sss_test_clients PUBLIC Boost::boost Threads::Threads
                      nlohmann_json::nlohmann_json GTest::gtest)
add_dependencies(sss_test_clients sssd)

add_executable(integration_tests ${SSS_INTEGRATION_TESTS} images.cpp model_client.cpp)
target_compile_definitions(integration_tests PRIVATE SSSD_PATH="$<TARGET_FILE:sssd>" SSS_LOAD_PATH="$<TARGET_FILE:sss-load>"
                           SSS_FAULT_INJECTION=$<BOOL:${SSS_FAULT_INJECTION}>)
target_link_libraries(integration_tests PRIVATE sss_test_clients sss_test_command sss_motion_fidelity GTest::gtest_main
                      PkgConfig::TURBOJPEG
                      PkgConfig::VPX OpenSSL::SSL sss_test_glb sss_test_hdr OpenSSL::Crypto)
# Unity batches of three (sss_add_gtests, tests/CMakeLists.txt): these files are the largest.
set_target_properties(integration_tests PROPERTIES UNITY_BUILD_BATCH_SIZE 3)
add_dependencies(integration_tests sssd sss-load)
# RECORD_CONTRACT: every message and response the suite receives or sends is checked against
# proto/ after it (contract_integration_tests_messages; tests/contract/).
# SHARDS: two side by side in the sanitizer stages (SSS_TEST_SHARDS, CMakePresets.json).
sss_add_gtests(integration_tests integration 120 RECORD_CONTRACT SHARDS ${SSS_TEST_SHARDS})
