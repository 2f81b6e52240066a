// loader.h — finding the Vulkan loader at run time, through volk.
//
// kdar links no Vulkan function directly: volkInitialize() dlopens
// libvulkan.so.1 on first use. Without a loader, kdar still runs (CPU
// reference path) and `kdar info` says so instead of failing to start.
#pragma once

#include <cstdint>
#include <string>

namespace kdar::vk {

// True when the loader was found (once per process; later calls are free).
// On failure *whyNot (if given) says what is missing.
bool loadVulkanLoader(std::string* whyNot = nullptr);

// The loader's instance version (VK_MAKE_API_VERSION); 0 without a loader.
std::uint32_t loaderApiVersion();

}  // namespace kdar::vk
