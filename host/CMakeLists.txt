# kdar_host: the library (public headers under include/kdar/), and the kdar CLI.
# Each area lists its own sources in a fragment (scene/sources.cmake, ...), so
# that areas can grow independently; every source is named explicitly.
add_library(kdar_host STATIC)
target_sources(kdar_host PRIVATE
  bytes.cpp
  render_space.cpp
  render_job.cpp
  multi_device.cpp
)
include(scene/sources.cmake)
include(tracer/sources.cmake)
include(film/sources.cmake)
include(sampler/sources.cmake)
include(vk/sources.cmake)
include(vk_trace/sources.cmake)
include(vk_kdtree/sources.cmake)
include(crosscheck/sources.cmake)
include(analytic/sources.cmake)
include(scaleout/sources.cmake)

target_include_directories(kdar_host
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Internal headers are reachable as "scene/scene.h" etc. for tests and the CLI.
target_include_directories(kdar_host INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
kdar_precompile_headers(kdar_host <array> <atomic> <chrono> <cstddef> <mutex> <glm/glm.hpp>)
target_link_libraries(kdar_host
  PUBLIC kdar_shaders kdar_cpu_reference kdar_spirv glm::glm
  PRIVATE embree OpenEXR::OpenEXR OpenEXR::OpenEXRCore TBB::tbb fmt::fmt PNG::PNG nlohmann_json::nlohmann_json
          Vulkan::Headers ${CMAKE_DL_LIBS} Threads::Threads)

add_executable(kdar)
include(cli/sources.cmake)
target_include_directories(kdar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kdar PRIVATE kdar_host CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(kdar PRIVATE KDAR_VERSION="${PROJECT_VERSION}")
# Debian's CLI11 is header-only, and every translation unit that includes it
# compiles its namespace-scope validators again (9 s at -O2, 25 s under ASan):
# the CLI is built as two unity chunks, so that happens twice, not fourteen times.
set_target_properties(kdar PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)

# The reference cache's key (cli/reference_cache.cpp) covers the code that
# decides a reference's pixels: the shared tracer and shading headers (named
# here), and kdar_host's own scene, tracer and film sources and sobol sampler
# (taken from its source list, so a file added there is covered). An edit to
# any of them re-runs configure (CMAKE_CONFIGURE_DEPENDS) and gives new keys,
# so no stale reference is reused.
# Every shared tracer header, by name (layered.h was once missed, so editing it
# kept stale references: ReferenceCache.KeyCoversEveryTracerHeader in
# tests/cli_reference_test.cpp fails for a header in shaders/tracer/ that is
# not listed here).
set(KDAR_TRACER_HEADERS)
foreach(h alpha bsdf bvh_traverse camera env_light envmap features hit_material intersect layered lens motion noise ray scene_abi shading shape_uv surface texture tmath)
  list(APPEND KDAR_TRACER_HEADERS ${PROJECT_SOURCE_DIR}/shaders/tracer/${h}.h)
endforeach()
set(KDAR_PIXEL_SOURCES
  ${PROJECT_SOURCE_DIR}/shaders/prelude.h ${PROJECT_SOURCE_DIR}/shaders/rng.h ${PROJECT_SOURCE_DIR}/shaders/lds.h
  ${KDAR_TRACER_HEADERS}
  ${CMAKE_CURRENT_SOURCE_DIR}/sampler/sobol.h ${CMAKE_CURRENT_SOURCE_DIR}/sampler/sobol_points.h)
get_target_property(kdar_host_sources kdar_host SOURCES)
foreach(f IN LISTS kdar_host_sources)
  if(f MATCHES "(^|/)(scene|tracer|film)/[^/]+\\.cpp$" OR f MATCHES "(^|/)sampler/(sobol_sampler|pixel_sampler)\\.cpp$")
    if(NOT IS_ABSOLUTE "${f}")
      set(f "${CMAKE_CURRENT_SOURCE_DIR}/${f}")
    endif()
    list(APPEND KDAR_PIXEL_SOURCES "${f}")
  endif()
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${KDAR_PIXEL_SOURCES})
# The list, one path a line, for the test that checks it covers shaders/tracer/.
string(REPLACE ";" "\n" kdar_pixel_lines "${KDAR_PIXEL_SOURCES}")
file(WRITE ${PROJECT_BINARY_DIR}/kdar_pixel_sources.txt "${kdar_pixel_lines}\n")
set(kdar_pixel_hashes "")
foreach(f IN LISTS KDAR_PIXEL_SOURCES)
  file(SHA256 ${f} h)
  string(APPEND kdar_pixel_hashes "${h}")
endforeach()
string(SHA256 kdar_pixel_hash "${kdar_pixel_hashes}")
string(SUBSTRING "${kdar_pixel_hash}" 0 16 kdar_pixel_hash)
target_compile_definitions(kdar PRIVATE KDAR_PIXEL_CODE_HASH="${kdar_pixel_hash}")
