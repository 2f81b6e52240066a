target_sources(kdar_host PRIVATE
  sampler/pixel_sampler.cpp
  sampler/random_sampler.cpp
  sampler/sobol_sampler.cpp
  sampler/stratified_sampler.cpp
  sampler/mitchell_sampler.cpp
  sampler/sampler_registry.cpp
  sampler/kd_config.cpp
  sampler/budget.cpp
  sampler/stage1.cpp
  sampler/validate_tree.cpp
  sampler/accuracy_shadow.cpp
  sampler/kdtree_sampler.cpp
  sampler/cpu_wave_backend.cpp
)
