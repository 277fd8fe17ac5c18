cmake_minimum_required(VERSION 3.25)
project(sss_remote_skin LANGUAGES CXX VERSION 0.1.0)

# Remote skin-rendering service: a Vulkan (lavapipe-friendly) deferred skin renderer with
# screen-space subsurface scattering, its command-line tools, and the sssd streaming server.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(SSS_DEFAULT_ASSET_DIR "${CMAKE_SOURCE_DIR}/.assets" CACHE PATH
    "Asset folder used when neither --assets nor SSS_ASSET_DIR is given")
set(SSS_TEAPOT_JS "${CMAKE_SOURCE_DIR}/web_client/node_modules/teapot/teapot.js" CACHE FILEPATH
    "teapot.js from the npm package 'teapot' (installed by the set-up step)")

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

include(cmake/embed.cmake)

enable_testing()

add_subdirectory(proto)
add_subdirectory(shaders)
add_subdirectory(renderer)
option(SSS_BUILD_SERVER "Build sssd and its tests" ON)
if(SSS_BUILD_SERVER AND EXISTS ${CMAKE_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
add_subdirectory(tests)
