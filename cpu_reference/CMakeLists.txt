# kdar_cpu_reference: the CPU execution of the kernels in shaders/ over the same
# flat buffers. It runs the kernels' loops (TBB); the math is included from
# shaders/, never rewritten here.
add_library(kdar_cpu_reference STATIC)
target_sources(kdar_cpu_reference PRIVATE
  parallel.cpp
)
include(sources.cmake)
target_include_directories(kdar_cpu_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kdar_cpu_reference PUBLIC kdar_shaders TBB::tbb)
include(kdtree/sources.cmake)
