target_sources(kdar_host PRIVATE
  scene/derive_space.cpp
)
