# Integration tests: the real build/bin/sssd on a free port, driven by Beast WebSocket and
# HTTP clients. Frames are small (160x90 .. 640x360) so the suite stays fast on lavapipe.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
file(GLOB SSS_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(integration_tests ${SSS_INTEGRATION_TESTS} sssd_process.cpp clients.cpp images.cpp
               model_client.cpp
               ${CMAKE_SOURCE_DIR}/server/frame_header.cpp ${CMAKE_SOURCE_DIR}/tests/bench/vp8_decoder.cpp)
target_include_directories(integration_tests PRIVATE ${CMAKE_SOURCE_DIR}/server
                           ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests/bench)
target_compile_definitions(integration_tests PRIVATE SSSD_PATH="$<TARGET_FILE:sssd>"
                           BOOST_BEAST_USE_STD_STRING_VIEW
                           SSS_FAULT_INJECTION=$<BOOL:${SSS_FAULT_INJECTION}>)
target_link_libraries(integration_tests PRIVATE GTest::gtest_main Boost::boost Threads::Threads
                      nlohmann_json::nlohmann_json PkgConfig::TURBOJPEG PkgConfig::STB
                      PkgConfig::VPX OpenSSL::SSL sss_test_glb OpenSSL::Crypto)
add_dependencies(integration_tests sssd)
sss_add_gtests(integration_tests integration 120)
