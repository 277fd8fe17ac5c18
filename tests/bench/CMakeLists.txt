# bench/: the video benchmark (docs/video.md) and the SSIM it shares with the integration tests
# (the VP8 decoder is server/tools/vp8_decoder.h). Not a test: run build/bin/sss-video-bench by
# hand (its command is in docs).
add_executable(sss-video-bench video_bench.cpp ssim.cpp)
target_include_directories(sss-video-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sss-video-bench PRIVATE sss_server sss_tool_options sss_motion_fidelity PkgConfig::TURBOJPEG)

# The generated model of docs/models.md's measurements (upload to first frame, cache bytes).
add_executable(make-bench-model make_bench_model.cpp)
target_link_libraries(make-bench-model PRIVATE sss_cli sss_test_glb sss_codec)
