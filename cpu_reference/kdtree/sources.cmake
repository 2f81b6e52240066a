# kd-tree kernels (shaders/kdtree/*.h) run on the CPU over flat buffers; one file
# per shader of shaders/kd_*.comp (kd_rounds.cpp: select, throw, trace, insert).
target_sources(kdar_cpu_reference PRIVATE
  kdtree/kd_wave.cpp
  kdtree/kd_build.cpp
  kdtree/kd_generation.cpp
  kdtree/kd_rounds.cpp
  kdtree/kd_noise.cpp
  kdtree/kd_splat.cpp
  kdtree/sobol_table.cpp
)
