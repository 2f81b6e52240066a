# kdar_tests: unit, end-to-end and bad-input tests (GoogleTest).
# kdar_vulkan_tests: everything that needs a Vulkan device (ctest label "vulkan").
# Each area adds its files in a fragment; the CLI binary is passed to tests that run it.
include(GoogleTest)

# lavapipe JITs each pipeline at its first use; a build-tree cache keeps the runs
# fast and independent of the user's ~/.cache. A second build tree (the
# sanitized one, tools/ci-sanitize.sh) may point at the first one's cache:
# Mesa keys its entries by driver build and shader, not by the program.
set(KDAR_MESA_SHADER_CACHE_DIR "${CMAKE_BINARY_DIR}/mesa-shader-cache" CACHE PATH
  "MESA_SHADER_CACHE_DIR for the tests that run on lavapipe")
set(KDAR_MESA_CACHE "MESA_SHADER_CACHE_DIR=${KDAR_MESA_SHADER_CACHE_DIR}")

# Several labels on every test gtest_discover_tests finds in `target`:
# its PROPERTIES argument flattens a list value, so LABELS "a;b" kept only "a"
# (and swallowed the next property). The discovered names are known only when
# ctest reads the generated file, so a second file, included after it, labels
# them from the TEST_LIST variable it sets.
# The same file makes each test whose name says lavapipe (any case) wait for
# the fixture that compiles the kernels (lavapipe_kernels, below).
function(kdar_discover_tests target labels)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_LIST ${target}_TESTS ${ARGN})
  set(file "${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake")
  file(WRITE "${file}" "set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${labels}\")
foreach(t IN LISTS ${target}_TESTS)
  if(t MATCHES \"[Ll]avapipe\")
    set_tests_properties(\"\${t}\" PROPERTIES FIXTURES_REQUIRED lavapipe_kernels)
  endif()
endforeach()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${file}")
endfunction()

# lavapipe compiles a pipeline at its first use and Mesa caches it
# (KDAR_MESA_CACHE), but tests started together each compiled the kernels
# again: in CI the trace kernel's cold compile (about 40 s) ran in five
# processes at once. This test compiles every kernel once (a crosscheck runs
# them all); the tests that use lavapipe require it, and the CPU tests run
# beside it. Without a lavapipe device it does nothing: those tests skip.
add_test(NAME lavapipe_kernels_compiled COMMAND sh -c
  "\"$0\" crosscheck \"$1\" --res 8x8 --spp 1 --device lavapipe || echo 'no lavapipe: the tests that need it skip'"
  "$<TARGET_FILE:kdar>" "${PROJECT_SOURCE_DIR}/scenes/default.pbrt")
set_tests_properties(lavapipe_kernels_compiled PROPERTIES FIXTURES_SETUP lavapipe_kernels LABELS "vulkan"
  COST 100000 ENVIRONMENT "${KDAR_MESA_CACHE}")
add_executable(kdar_tests)
target_sources(kdar_tests PRIVATE
  render_space_test.cpp
  rng_test.cpp
  random_sampler_test.cpp
  baseline_samplers_test.cpp
  cli_test.cpp
  cli_limits_test.cpp
  cli_reference_test.cpp
  time_budget_test.cpp
  bench_grid_cli_test.cpp
)
include(scene_tests.cmake)
include(tracer_tests.cmake)
include(film_tests.cmake)
include(sampler_tests.cmake)
target_link_libraries(kdar_tests PRIVATE kdar_host GTest::gtest GTest::gtest_main fmt::fmt)
target_compile_definitions(kdar_tests PRIVATE
  KDAR_CLI="$<TARGET_FILE:kdar>"
  KDAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KDAR_PIXEL_SOURCES_FILE="${PROJECT_BINARY_DIR}/kdar_pixel_sources.txt")
add_dependencies(kdar_tests kdar)
kdar_precompile_headers(kdar_tests <gtest/gtest.h> <random>)  # cmake/PrecompiledHeaders.cmake
kdar_discover_tests(kdar_tests "cpu" PROPERTIES ENVIRONMENT "${KDAR_MESA_CACHE}")

# kdar_extremes_tests: both samplers at the edges of the documented ranges
# (docs/limits.md); label "extremes" (and "cpu": they need no device).
add_executable(kdar_extremes_tests extremes_test.cpp)
target_link_libraries(kdar_extremes_tests PRIVATE kdar_host GTest::gtest GTest::gtest_main)
kdar_discover_tests(kdar_extremes_tests "extremes;cpu")

# kdar_accuracy_shadow_tests: the accuracy shadow bounds the float error of each
# stage at the extremes (docs/limits.md); labels "extremes" and "cpu".
add_executable(kdar_accuracy_shadow_tests accuracy_shadow_test.cpp)
target_link_libraries(kdar_accuracy_shadow_tests PRIVATE kdar_host GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(kdar_accuracy_shadow_tests PRIVATE KDAR_CLI="$<TARGET_FILE:kdar>")
add_dependencies(kdar_accuracy_shadow_tests kdar)
kdar_discover_tests(kdar_accuracy_shadow_tests "extremes;cpu")

# kdar_scene_extremes_tests: scenes and cameras at the edges (degenerate and
# needle triangles, scaled scenes, a camera inside an object, focus and lens,
# shutter and motion) through both CPU tracers and both samplers, and the
# kdar binary where the error must name file:line; label "extremes" and "cpu".
add_executable(kdar_scene_extremes_tests scene_geometry_extremes_test.cpp scene_camera_extremes_test.cpp)
target_link_libraries(kdar_scene_extremes_tests PRIVATE kdar_host GTest::gtest GTest::gtest_main fmt::fmt)
target_compile_definitions(kdar_scene_extremes_tests PRIVATE KDAR_CLI="$<TARGET_FILE:kdar>")
add_dependencies(kdar_scene_extremes_tests kdar)
# LavapipeCrosscheckStaysBitIdentical runs `kdar crosscheck --device lavapipe`
# (skipped without it), with the build tree's Mesa shader cache as the vulkan tests.
kdar_discover_tests(kdar_scene_extremes_tests "extremes;cpu"
  PROPERTIES ENVIRONMENT "${KDAR_MESA_CACHE}")

# Every executable whose tests carry the "cpu" label: tools/ci-sanitize.sh
# builds this target (not the Vulkan tests) in its sanitized tree.
add_custom_target(kdar_cpu_tests DEPENDS kdar kdar_tests kdar_extremes_tests kdar_accuracy_shadow_tests
  kdar_scene_extremes_tests)

include(vulkan_tests.cmake)
include(mpi_tests.cmake)
