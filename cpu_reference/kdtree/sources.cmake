# kd-tree kernels (shaders/kdtree/*.h) run on the CPU over flat buffers.
target_sources(kdar_cpu_reference PRIVATE
  kdtree/kd_wave.cpp
  kdtree/kd_run.cpp
)
