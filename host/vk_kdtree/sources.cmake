# vk_kdtree: the kd-tree kernels (shaders/kd_*.comp) on a Vulkan device.
include_guard(GLOBAL)
target_sources(kdar_host PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/device_wave.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vulkan_wave_backend.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vulkan_render_device.cpp
)
