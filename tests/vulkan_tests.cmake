# vulkan tests: a SEPARATE executable, kdar_vulkan_tests (needs a Vulkan
# device; ctest label "vulkan"), and three ways to run it:
#   1. every test on its own (gtest_discover_tests);
#   2. vulkan_sync_validation: the binary (less two every-scene repeats) under
#      VK_LAYER_KHRONOS_validation with synchronization validation, the kdar
#      processes its CLI tests start included (tests/run_cli.h);
#   3. vulkan_gpu_assisted_validation: a small subset under GPU-assisted
#      validation (instrumented shaders are slow on lavapipe).
# The fixture fails a test on any validation message (tests/vulkan_fixture.h).
# Env names checked against the Debian 12 layer (1.3.239): VK_LAYER_ENABLES in
# /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json.
add_executable(kdar_vulkan_tests)
set(KDAR_VULKAN_TEST_SOURCES
  vulkan_context_test.cpp
  vulkan_buffer_test.cpp
  vulkan_selftest_test.cpp
  vulkan_timer_test.cpp
  vulkan_trace_test.cpp
  vulkan_crosscheck_test.cpp
  kd_kernels_test.cpp
  kd_random_crosscheck_test.cpp
  vulkan_bench_cli_test.cpp
  vulkan_multi_device_test.cpp
)
target_sources(kdar_vulkan_tests PRIVATE ${KDAR_VULKAN_TEST_SOURCES})
set_source_files_properties(${KDAR_VULKAN_TEST_SOURCES} PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)
target_link_libraries(kdar_vulkan_tests PRIVATE kdar_host GTest::gtest GTest::gtest_main fmt::fmt)
kdar_precompile_headers(kdar_vulkan_tests <gtest/gtest.h> <random>)  # cmake/PrecompiledHeaders.cmake
target_include_directories(kdar_vulkan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(kdar_vulkan_tests PRIVATE
  KDAR_CLI="$<TARGET_FILE:kdar>"
  KDAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(kdar_vulkan_tests kdar)
# The Vulkan trace path and the crosscheck live in kdar_host; their fragments
# belong in host/CMakeLists.txt (include(vk_trace/sources.cmake),
# include(crosscheck/sources.cmake)). Until they are listed there they are
# included here; include_guard(GLOBAL) makes a second include a no-op.
include(${PROJECT_SOURCE_DIR}/host/vk_trace/sources.cmake)
include(${PROJECT_SOURCE_DIR}/host/crosscheck/sources.cmake)

# KDAR_MESA_CACHE (tests/CMakeLists.txt): the build tree's Mesa shader cache.
# Every vulkan test runs on lavapipe in CI: each waits for the kernels'
# compilation (lavapipe_kernels_compiled, tests/CMakeLists.txt).
gtest_discover_tests(kdar_vulkan_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "vulkan" ENVIRONMENT "${KDAR_MESA_CACHE}" FIXTURES_REQUIRED lavapipe_kernels)

# Every test but the two that repeat the kd and trace pipelines over all seven
# bundled scenes: under the layer they would take half its time to record the
# same command streams again (the other crosscheck tests cover each camera,
# path tracing and the kd-tree's waves). Nor the multi-device render (about 25 s
# under the layer): each of its contexts records one device's command streams
# for a share of the subspaces, streams the single-device tests validate, and
# the contexts share no Vulkan object for the layer to check between them.
add_test(NAME vulkan_sync_validation COMMAND kdar_vulkan_tests
  "--gtest_filter=-*OnEveryBundledScene:*EveryBundledSceneIsBitIdentical*:MultiDevice.SeveralLavapipeContexts*")
# COST: the longest test (about 100 s on lavapipe) starts first, so that under
# -j2 the rest runs beside it rather than after it (a fresh build tree has no
# timing history for ctest to order by).
set_tests_properties(vulkan_sync_validation PROPERTIES LABELS "vulkan" TIMEOUT 600 COST 10000
  FIXTURES_REQUIRED lavapipe_kernels
  ENVIRONMENT "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation;VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;${KDAR_MESA_CACHE}")

add_test(NAME vulkan_gpu_assisted_validation COMMAND kdar_vulkan_tests
  "--gtest_filter=*GpuAssisted*:*BufferRoundTripDirect:*RebindingBetweenDispatches*:*ManyDispatches*")
set_tests_properties(vulkan_gpu_assisted_validation PROPERTIES LABELS "vulkan" TIMEOUT 600
  FIXTURES_REQUIRED lavapipe_kernels
  ENVIRONMENT "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation;VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT;${KDAR_MESA_CACHE}")

# kdar_vulkan_extremes_tests: the Vulkan path at the device's own limits
# (labels "vulkan;extremes"; tens of seconds on lavapipe, skipped on GPUs whose
# buffer range would make the image minutes long).
add_executable(kdar_vulkan_extremes_tests vulkan_extremes_test.cpp)
set_source_files_properties(vulkan_extremes_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)
target_link_libraries(kdar_vulkan_extremes_tests PRIVATE kdar_host GTest::gtest GTest::gtest_main)
target_include_directories(kdar_vulkan_extremes_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
kdar_discover_tests(kdar_vulkan_extremes_tests "vulkan;extremes" PROPERTIES TIMEOUT 600 ENVIRONMENT "${KDAR_MESA_CACHE}"
  FIXTURES_REQUIRED lavapipe_kernels)
