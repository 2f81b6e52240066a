// check.cpp — VkResult names and the throwing check (see check.h).
#include "vk/check.h"

#include <cstdio>

#include "kdar/error.h"

namespace kdar::vk {

std::string resultName(VkResult r) {
    switch (r) {
#define KDAR_CASE(x) case x: return #x;
        KDAR_CASE(VK_SUCCESS)
        KDAR_CASE(VK_NOT_READY)
        KDAR_CASE(VK_TIMEOUT)
        KDAR_CASE(VK_INCOMPLETE)
        KDAR_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        KDAR_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        KDAR_CASE(VK_ERROR_INITIALIZATION_FAILED)
        KDAR_CASE(VK_ERROR_DEVICE_LOST)
        KDAR_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        KDAR_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        KDAR_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        KDAR_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        KDAR_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        KDAR_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        KDAR_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        KDAR_CASE(VK_ERROR_FRAGMENTED_POOL)
        KDAR_CASE(VK_ERROR_UNKNOWN)
        KDAR_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        KDAR_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        KDAR_CASE(VK_ERROR_FRAGMENTATION)
        KDAR_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
#undef KDAR_CASE
        default: return "VkResult(" + std::to_string(int(r)) + ")";
    }
}

void vkCheck(VkResult result, const std::string& what) {
    if (result >= 0) return;
    throw Error("Vulkan: " + what + " failed: " + resultName(result));
}

}  // namespace kdar::vk
