find_package(GTest REQUIRED)
include(GoogleTest)

# Every test runs with the Vulkan validation layer on; a validation message fails the test.
set(SSS_TEST_ENV "SSS_VALIDATION=1")

# One ctest test per gtest test (the default: `ctest -R Name` runs one, a failure names it), or,
# with SSS_TESTS_PER_BINARY (the asan and tsan presets), one ctest test per suite binary: one
# process runs all of its tests, so a fixture's sssd (SetUpTestSuite) starts once for all the
# tests of that fixture instead of once per test. That start-up, a second or so here, takes
# several under a sanitizer, and was most of the integration suite's time in those stages
# (docs/ci.md). The gtest output (every test by name) is printed when the binary fails.
option(SSS_TESTS_PER_BINARY "Register each gtest binary as one ctest test (sanitizer presets)" OFF)
# SHARDS N (with SSS_TESTS_PER_BINARY): the binary as N ctest tests instead, each running every
# Nth of its tests (gtest's GTEST_TOTAL_SHARDS / GTEST_SHARD_INDEX), for a suite that keeps only
# one core of two busy; `ctest -j2` then runs two shards side by side. Under ThreadSanitizer the
# integration suite took 417 s alone and 260 s as two shards (docs/ci.md). Each shard starts
# its own fixtures' sssd, a few seconds a fixture under a sanitizer, which is why the shard
# count is the sanitizer presets' SSS_TEST_SHARDS (default 1) and not always on.
set(SSS_TEST_SHARDS 1 CACHE STRING "ctest tests per suite binary for sss_add_gtests(... SHARDS) suites")
#
# The suites' own code is compiled without optimisation (-O0 comes after the build type's -O):
# its speed does not matter, since what it tests (sssd, the renderer, the libraries) keeps the
# build's flags, and the test files (Beast clients, gtest) were more than half of the compile
# time of every build that has them (docs/ci.md). Sanitizers instrument -O0 code all the same.
#
# And in unity batches (four files a batch unless the target sets its own size): a test file
# spends most of its compile time parsing gtest, Beast and nlohmann::json and instantiating
# the same templates, which a batch does once. So helpers in a test file's anonymous namespace
# need names no other file of its binary uses; a fixture of an anonymous namespace in a file
# that a batch #includes warns (-Wsubobject-linkage) for no reason here.
#
# RECORD_CONTRACT: the suite's clients record what they exchange with sssd (every /ws text
# message each way, every HTTP response; tests/integration/clients.h) into
# <build>/test-output/contract/<target>.jsonl, and ctest checks that recording against proto/
# after the suite (contract_<target>_messages, the cleanup of the fixture the suite's tests
# require; contract_<target>_reset empties the file before them). Either way of registering
# the tests gets both, also `ctest -R OneTest`.
find_program(SSS_NODE_EXECUTABLE node)
if(NOT SSS_NODE_EXECUTABLE)
  set(SSS_NODE_EXECUTABLE node) # not found: the tests that need it fail, they are not skipped
endif()
function(sss_add_gtests target label timeout)
  cmake_parse_arguments(ARG "RECORD_CONTRACT" "SHARDS" "" ${ARGN})
  set(extra)
  if(ARG_RECORD_CONTRACT)
    set(recording ${CMAKE_BINARY_DIR}/test-output/contract/${target}.jsonl)
    set(script ${CMAKE_SOURCE_DIR}/tests/contract/validate_recording.mjs)
    add_test(NAME contract_${target}_reset COMMAND ${SSS_NODE_EXECUTABLE} ${script} --reset ${recording})
    add_test(NAME contract_${target}_messages COMMAND ${SSS_NODE_EXECUTABLE} ${script} ${recording})
    # The reset goes with the suite's label only: `ctest -L contract` then checks the last
    # recording again instead of emptying it with nothing run to fill it.
    set_tests_properties(contract_${target}_reset PROPERTIES FIXTURES_SETUP contract_${target}
                         LABELS "${label}" TIMEOUT 60)
    set_tests_properties(contract_${target}_messages PROPERTIES FIXTURES_CLEANUP contract_${target}
                         LABELS "${label};contract" TIMEOUT 120)
    set(extra ENVIRONMENT_MODIFICATION "SSS_CONTRACT_LOG=set:${recording}"
              FIXTURES_REQUIRED contract_${target})
  endif()
  target_compile_options(${target} PRIVATE -O0 $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
  get_target_property(batch ${target} UNITY_BUILD_BATCH_SIZE)
  if(NOT batch)
    set(batch 4)
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
  if(SSS_TESTS_PER_BINARY)
    set(shards 1)
    if(ARG_SHARDS GREATER 1)
      set(shards ${ARG_SHARDS})
    endif()
    math(EXPR last "${shards} - 1")
    foreach(shard RANGE ${last})
      set(name ${target})
      set(env ${SSS_TEST_ENV})
      if(shards GREATER 1)
        set(name ${target}_shard${shard})
        list(APPEND env GTEST_TOTAL_SHARDS=${shards} GTEST_SHARD_INDEX=${shard})
      endif()
      add_test(NAME ${name} COMMAND ${target})
      set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}" LABELS ${label} TIMEOUT 3600 ${extra})
    endforeach()
  else()
    gtest_discover_tests(${target} PROPERTIES ENVIRONMENT "${SSS_TEST_ENV}" LABELS ${label}
                         TIMEOUT ${timeout} ${extra} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# support/: running a command line and capturing what it prints (the command-line tools'
# tests), and the test glTF writer (models are generated in code), shared by unit, integration
# and fuzz-seed code.
add_library(sss_test_command STATIC support/run_command.cpp)
target_include_directories(sss_test_command PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_library(sss_test_glb STATIC support/glb_writer.cpp)
target_include_directories(sss_test_glb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(sss_test_glb PUBLIC nlohmann_json::nlohmann_json PRIVATE sss_codec draco::draco)

# support/: HDR environment files made in code (.hdr through stb_image_write, .exr through
# tinyexr), for the unit, integration and fuzz-seed code.
add_library(sss_test_hdr STATIC support/hdr_writer.cpp)
target_include_directories(sss_test_hdr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(sss_test_hdr PRIVATE PkgConfig::STB tinyexr::tinyexr)

# unit/: pure CPU code (parameters, kernels, colour, loaders, codecs, the frame's plan). No device needed.
file(GLOB SSS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(unit_tests ${SSS_UNIT_TESTS})
target_link_libraries(unit_tests PRIVATE sss_proto sss_scene sss_plan sss_codec sss_test_glb sss_test_hdr GTest::gtest_main
                      nlohmann_json::nlohmann_json PkgConfig::TURBOJPEG PkgConfig::STB)
target_compile_definitions(unit_tests PRIVATE SSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
sss_add_gtests(unit_tests unit 1500)

# render/: images rendered on the Vulkan device (lavapipe in CI) with validation on.
file(GLOB SSS_RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
if(SSS_RENDER_TESTS)
  add_executable(render_tests ${SSS_RENDER_TESTS})
  # sss_converge_metrics: anti_aliasing_test measures the outline as sss-converge does.
  target_link_libraries(render_tests PRIVATE sss_renderer sss_converge_metrics sss_test_glb GTest::gtest_main PkgConfig::STB)
  target_compile_definitions(render_tests PRIVATE SSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  sss_add_gtests(render_tests render 600)
endif()

if(SSS_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(SSS_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

if(SSS_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(SSS_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/soak/CMakeLists.txt)
  add_subdirectory(soak)
endif()

# cli/: the command-line tools as a user runs them, and the parser they share (cli/).
add_executable(cli_tests cli/sss_render_cli_test.cpp cli/sss_bench_cli_test.cpp cli/command_line_test.cpp)
target_link_libraries(cli_tests PRIVATE sss_cli sss_proto sss_test_command sss_test_glb sss_test_hdr GTest::gtest_main nlohmann_json::nlohmann_json
                      PkgConfig::TURBOJPEG)
target_compile_definitions(cli_tests PRIVATE SSS_RENDER_BIN="$<TARGET_FILE:sss-render>" SSS_BENCH_BIN="$<TARGET_FILE:sss-bench>")
add_dependencies(cli_tests sss-render sss-bench)
sss_add_gtests(cli_tests cli 1500)

# converge/: sss-converge (how far a frame is from the converged image) and its tests; no server needed.
add_subdirectory(converge)

# e2e/: the web client in headless Chromium against a real sssd.
if(SSS_BUILD_SERVER)
  add_subdirectory(e2e)
endif()

# docs/: the documentation's links and the README's length.
add_subdirectory(docs)

# contract/: proto/ checked by the standard validators (redocly, swagger-parser, ajv).
add_subdirectory(contract)

# architecture/: server/'s rooms include one another along the declared arrows only.
add_subdirectory(architecture)

# fuzz/: libFuzzer targets, only in a fuzz build (SSS_FUZZ=ON, clang); .ci/fuzz runs them.
if(SSS_FUZZ)
  add_subdirectory(fuzz)
endif()
