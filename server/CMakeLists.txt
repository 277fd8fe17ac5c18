# sssd: the Boost.Beast streaming server, in rooms by concern (server/README.md), one static
# library per room, linked in the one direction the rooms' includes point:
#
#   app -> http -> session -> {stream, library, net} -> core
#
# tests/architecture/check_rooms.py checks that no #include runs against these arrows. The unit
# tests link sss_server (every room but app) without a socket and, as long as they do not touch
# render_service.o, without a Vulkan device.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
# VP8 for the interactive video stream (libvpx-dev: BSD licence, royalty-free; docs/video.md).
pkg_check_modules(VPX REQUIRED IMPORTED_TARGET GLOBAL vpx)
# RGBA to I420 for the VP8 encoder (libyuv-dev, BSD; ships no pkg-config file).
find_path(LIBYUV_INCLUDE_DIR libyuv.h REQUIRED)
find_library(LIBYUV_LIBRARY yuv REQUIRED)

# Fault injection (server/core/fault_injection.h): ON by default and in CI; with nothing armed
# in SSS_FAULTS each call site is one relaxed atomic load. OFF compiles the call sites away.
option(SSS_FAULT_INJECTION "Compile the SSS_FAULTS fault-injection hooks into sssd" ON)

# A room's library: its sources, unity batches of four. Nearly every file here includes Beast
# and nlohmann::json, whose parsing and template instantiation were most of its compile time in
# every build (the test, sanitizer and image builds alike; docs/ci.md). So a file's internal
# helpers need names no other file of its room uses (a clash is a compile error).
function(sss_server_room name)
  add_library(sssd_${name} STATIC ${ARGN})
  set_target_properties(sssd_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
endfunction()

# core: options (plain data), log, metrics, fault injection.
sss_server_room(core core/fault_injection.cpp core/log.cpp core/metrics.cpp core/server_options.cpp)
target_include_directories(sssd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sssd_core
  PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED
         SSS_FAULT_INJECTION=$<BOOL:${SSS_FAULT_INJECTION}>)
target_link_libraries(sssd_core PUBLIC Boost::boost Threads::Threads sss_proto sss_renderer
                      nlohmann_json::nlohmann_json)

# stream: the render thread and its scheduler, the frame header, the JPEG and VP8 encoders.
sss_server_room(stream stream/frame_encoder.cpp stream/frame_header.cpp stream/render_service.cpp
                stream/video_encoder.cpp stream/video_stream.cpp)
target_include_directories(sssd_stream PRIVATE ${LIBYUV_INCLUDE_DIR})
target_link_libraries(sssd_stream PUBLIC sssd_core PkgConfig::VPX PRIVATE ${LIBYUV_LIBRARY})

# library: the model and environment libraries (their shared content-addressed storage), the
# import workers, the cache of imported models and of prepared environments.
sss_server_room(library library/content_store.cpp library/environment_cache.cpp library/environment_library.cpp
                library/model_cache.cpp library/model_library.cpp)
# sss_codec: the environments' JPEG thumbnails
target_link_libraries(sssd_library PUBLIC sssd_core sss_scene PRIVATE sss_codec)

# net: the listener, the plain and TLS transports, the TLS context, per-address limits.
sss_server_room(net net/agones_sdk.cpp net/connection_limiter.cpp net/listener.cpp net/tls_context.cpp
                net/transport_plain.cpp net/transport_tls.cpp)
target_link_libraries(sssd_net PUBLIC sssd_core OpenSSL::SSL)
# The two transports stay out of the unity batches: they are the slowest files of the build
# (Beast's WebSocket and HTTP templates over a TLS stream), two translation units that two
# cores compile side by side. Under a sanitizer (CMakePresets.json: asan, tsan) they build
# without optimisation: instrumented, they took 2-3 minutes of one core each at -O1, and a
# sanitizer run does not measure how fast they move bytes.
set_source_files_properties(net/transport_plain.cpp net/transport_tls.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
if(SSS_SANITIZE)
  set_source_files_properties(net/transport_plain.cpp net/transport_tls.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()

# session: the driver and viewer WebSocket sessions, their registry, sharing, refinement, the
# /ws protocol.
sss_server_room(session session/protocol.cpp session/refinement.cpp session/session_registry.cpp
                session/share_hub.cpp session/video_channel.cpp session/viewer_session.cpp
                session/websocket_refinement.cpp session/websocket_session.cpp)
# share_hub.cpp: RAND_bytes and SHA-256 for watch tokens
target_link_libraries(sssd_session PUBLIC sssd_stream sssd_library sssd_net PRIVATE OpenSSL::Crypto)

# http: the pure request handler and its routes, static files, the access model, and the HTTP
# connection that answers requests or hands /ws over to a session.
sss_server_room(http http/access_control.cpp http/environment_routes.cpp http/http_session.cpp
                http/library_routes.cpp http/model_routes.cpp http/request_handler.cpp http/static_files.cpp)
target_link_libraries(sssd_http PUBLIC sssd_session)

# Every room but the process's main: what the server's unit tests and benchmarks link.
add_library(sss_server INTERFACE)
target_link_libraries(sss_server INTERFACE sssd_http)

# app: sssd's command line (server_cli.cpp, the one file of the server that parses options),
# apart from main.cpp so that the unit tests parse as sssd does.
sss_server_room(app app/server_cli.cpp)
target_compile_definitions(sssd_app PRIVATE SSS_DEFAULT_WEB_ROOT="${CMAKE_SOURCE_DIR}/web_client"
                                            SSS_DEFAULT_MODELS_DIR="${CMAKE_SOURCE_DIR}/.data/models"
                                            SSS_DEFAULT_ENVIRONMENTS_DIR="${CMAKE_SOURCE_DIR}/.data/environments")
target_link_libraries(sssd_app PUBLIC sssd_core sss_cli)

add_executable(sssd app/main.cpp)
target_link_libraries(sssd PRIVATE sssd_app sss_server)

# The load generator speaks only the wire protocol: it needs Beast, not the renderer.
# sss-load --fidelity decodes what it receives (TurboJPEG, libvpx) and the stills (stb); the VP8
# decoder is also what the video tests and benchmark check the stream with.
add_library(sss_motion_fidelity STATIC tools/motion_fidelity.cpp tools/vp8_decoder.cpp)
target_include_directories(sss_motion_fidelity PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_libraries(sss_motion_fidelity PUBLIC PkgConfig::VPX PRIVATE PkgConfig::TURBOJPEG PkgConfig::STB)
add_executable(sss-load tools/sss_load.cpp tools/rest_cycle.cpp stream/frame_header.cpp)
target_include_directories(sss-load PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sss-load PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
target_link_libraries(sss-load PRIVATE sss_cli sss_motion_fidelity Boost::boost Threads::Threads nlohmann_json::nlohmann_json)
