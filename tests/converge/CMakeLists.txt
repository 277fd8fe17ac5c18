# converge/: sss-converge, the measurement of converged stills against a supersampled
# reference (docs/convergence.md). Its image code is a library of its own so that the unit tests
# check the box filter, the masks and the PSNR without a device; the smoke test runs the tool.
add_library(sss_converge_metrics STATIC srgb_image.cpp frame_masks.cpp image_difference.cpp converge_views.cpp)
target_include_directories(sss_converge_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sss_converge_metrics PUBLIC sss_scene)  # srgb_transfer.h

add_executable(sss-converge sss_converge.cpp)
target_link_libraries(sss-converge PRIVATE sss_converge_metrics sss_tool_options nlohmann_json::nlohmann_json)

add_executable(converge_tests converge_metrics_test.cpp converge_cli_test.cpp)
target_link_libraries(converge_tests PRIVATE sss_converge_metrics sss_proto sss_test_command GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(converge_tests PRIVATE SSS_CONVERGE_BIN="$<TARGET_FILE:sss-converge>")
add_dependencies(converge_tests sss-converge)
sss_add_gtests(converge_tests converge 300)
