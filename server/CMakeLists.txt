# sssd: the Boost.Beast streaming server, its socket-free core and the sss-load benchmark.
#
# sss_server_core holds everything except main(): the unit tests link it without a socket and,
# as long as they do not touch render_service.o, without a Vulkan device.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
# VP8 for the interactive video stream (libvpx-dev: BSD licence, royalty-free; docs/video.md).
pkg_check_modules(VPX REQUIRED IMPORTED_TARGET GLOBAL vpx)
# RGBA to I420 for the VP8 encoder (libyuv-dev, BSD; ships no pkg-config file).
find_path(LIBYUV_INCLUDE_DIR libyuv.h REQUIRED)
find_library(LIBYUV_LIBRARY yuv REQUIRED)

# Fault injection (server/fault_injection.h): ON by default and in CI; with nothing armed in
# SSS_FAULTS each call site is one relaxed atomic load. OFF compiles the call sites away.
option(SSS_FAULT_INJECTION "Compile the SSS_FAULTS fault-injection hooks into sssd" ON)

add_library(sss_server_core STATIC
  access_control.cpp
  connection_limiter.cpp
  fair_scheduler.h
  fault_injection.cpp
  frame_encoder.cpp
  frame_header.cpp
  http_session.cpp
  listener.cpp
  log.cpp
  metrics.cpp
  model_cache.cpp
  model_import_service.cpp
  model_library.cpp
  model_routes.cpp
  protocol.cpp
  refinement.cpp
  render_service.cpp
  request_handler.cpp
  server_options.cpp
  session_registry.cpp
  share_hub.cpp
  static_files.cpp
  tls_context.cpp
  transport_plain.cpp
  transport_tls.cpp
  video_channel.cpp
  video_encoder.cpp
  video_stream.cpp
  viewer_session.cpp
  websocket_refinement.cpp
  websocket_session.cpp
  ws_setup.h)
target_include_directories(sss_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${LIBYUV_INCLUDE_DIR})
target_compile_definitions(sss_server_core
  PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED
         SSS_FAULT_INJECTION=$<BOOL:${SSS_FAULT_INJECTION}>
  PRIVATE SSS_DEFAULT_WEB_ROOT="${CMAKE_SOURCE_DIR}/web_client"
          SSS_DEFAULT_MODELS_DIR="${CMAKE_SOURCE_DIR}/.data/models")
target_link_libraries(sss_server_core
  PUBLIC Boost::boost Threads::Threads sss_proto sss_renderer nlohmann_json::nlohmann_json
         OpenSSL::SSL PkgConfig::VPX
  PRIVATE OpenSSL::Crypto ${LIBYUV_LIBRARY})  # share_hub.cpp: RAND_bytes and SHA-256 for watch tokens
# Under a sanitizer (CMakePresets.json: asan, tsan) the two transports build without
# optimisation: Beast's WebSocket and HTTP templates over a TLS stream, instrumented, took 2-3
# minutes of one core each at -O1, and a sanitizer run does not measure how fast they move
# bytes. Everywhere else they keep the build's flags.
if(SSS_SANITIZE)
  set_source_files_properties(transport_plain.cpp transport_tls.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()
# Unity batches of four: nearly every file here includes Beast and nlohmann::json, whose parsing
# and template instantiation were most of its compile time in every build (the test, sanitizer
# and image builds alike; docs/ci.md). The two transports stay on their own: they are the
# slowest files of the build, and two translation units that two cores compile side by side.
# So a file's internal helpers need names no other file here uses (a clash is a compile error).
set_target_properties(sss_server_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
set_source_files_properties(transport_plain.cpp transport_tls.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_executable(sssd main.cpp)
target_link_libraries(sssd PRIVATE sss_server_core)

# The load generator speaks only the wire protocol: it needs Beast, not the renderer.
add_executable(sss-load tools/sss_load.cpp tools/rest_cycle.cpp frame_header.cpp)
target_include_directories(sss-load PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sss-load PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
target_link_libraries(sss-load PRIVATE Boost::boost Threads::Threads nlohmann_json::nlohmann_json)
