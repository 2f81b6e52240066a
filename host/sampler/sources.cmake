target_sources(kdar_host PRIVATE
  sampler/random_sampler.cpp
  sampler/kd_config.cpp
  sampler/budget.cpp
  sampler/stage1.cpp
  sampler/validate_tree.cpp
  sampler/kdtree_sampler.cpp
  sampler/cpu_wave_backend.cpp
)
