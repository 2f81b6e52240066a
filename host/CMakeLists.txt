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
target_link_libraries(kdar_host
  PUBLIC kdar_shaders kdar_cpu_reference kdar_spirv glm::glm
  PRIVATE embree OpenEXR::OpenEXR OpenEXR::OpenEXRCore TBB::tbb fmt::fmt PNG::PNG nlohmann_json::nlohmann_json
          Vulkan::Headers ${CMAKE_DL_LIBS} Threads::Threads)

add_executable(kdar)
include(cli/sources.cmake)
target_include_directories(kdar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kdar PRIVATE kdar_host CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(kdar PRIVATE KDAR_VERSION="${PROJECT_VERSION}")
