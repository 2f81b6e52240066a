# vk_trace: the trace kernel on a Vulkan device (VulkanTracePath, makeVulkanIntegrand).
# Appends to kdar_host; include_guard so that including it from host/CMakeLists.txt
# and from tests/vulkan_tests.cmake adds the sources once.
include_guard(GLOBAL)
target_sources(kdar_host PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/scene_buffers.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vulkan_trace_path.cpp)
