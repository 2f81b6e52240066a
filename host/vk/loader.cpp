// loader.cpp — volkInitialize exactly once per process (see loader.h).
#include "vk/loader.h"

#include <mutex>

#include <volk.h>

namespace kdar::vk {

namespace {
// The loader is process-wide by nature (one dlopen); this is the only
// process-wide Vulkan state in kdar besides volk's own function pointers.
std::once_flag gOnce;
bool gLoaded = false;
}  // namespace

bool loadVulkanLoader(std::string* whyNot) {
    std::call_once(gOnce, [] { gLoaded = volkInitialize() == VK_SUCCESS; });
    if (!gLoaded && whyNot) *whyNot = "no Vulkan loader (libvulkan.so.1 could not be loaded)";
    return gLoaded;
}

std::uint32_t loaderApiVersion() {
    return loadVulkanLoader() ? volkGetInstanceVersion() : 0u;
}

}  // namespace kdar::vk
