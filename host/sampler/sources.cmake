target_sources(kdar_host PRIVATE
  sampler/random_sampler.cpp
)
