# vk: the thin Vulkan runtime (docs/vulkan.md) — every file named explicitly.
# Vulkan is reached only through volk, loaded at run time (volkInitialize), so a
# machine without libvulkan.so.1 still runs kdar on the CPU reference path.
# Debian ships volk as one source file; it is compiled into kdar_volk here.
# (Could move to the top level as `add_library(kdar_volk STATIC /usr/include/volk.c)`
# if another target ever needs volk without kdar_host.)
if(NOT TARGET kdar_volk)
  find_file(KDAR_VOLK_C volk.c PATHS /usr/include REQUIRED)
  add_library(kdar_volk STATIC ${KDAR_VOLK_C})
  set_target_properties(kdar_volk PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(kdar_volk PRIVATE -w)   # third-party C: not our warnings
  target_link_libraries(kdar_volk PUBLIC Vulkan::Headers ${CMAKE_DL_LIBS})
endif()

set(KDAR_VK_SOURCES
  vk/check.cpp
  vk/loader.cpp
  vk/message_log.cpp
  vk/instance.cpp
  vk/device_info.cpp
  vk/context.cpp
  vk/buffer.cpp
  vk/pipeline.cpp
  vk/kernel.cpp
  vk/recorder.cpp
  vk/timer.cpp
)
target_sources(kdar_host PRIVATE ${KDAR_VK_SOURCES})
# `VkFoo info{VK_STRUCTURE_TYPE_FOO}` (sType set, the rest zero) is the Vulkan
# idiom; -Wextra would flag every such line.
set_source_files_properties(${KDAR_VK_SOURCES} PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)
# Headers of host/vk include <volk.h>: users of kdar_host (tests, CLI) need it too.
target_link_libraries(kdar_host PUBLIC kdar_volk)
