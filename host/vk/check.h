// check.h — turning a failed VkResult into one clear kdar::Error.
//
// Every Vulkan call that can fail goes through vkCheck(result, "what"), so the
// user sees "Vulkan: vkCreateBuffer('samples') failed: VK_ERROR_OUT_OF_DEVICE_MEMORY"
// instead of a crash later on.
#pragma once

#include <string>

#include "kdar/bytes.h"

#include <volk.h>

namespace kdar::vk {

// The enum's name, e.g. "VK_ERROR_DEVICE_LOST"; "VkResult(-13)" when unknown.
std::string resultName(VkResult result);

// Throws kdar::Error when result < 0 (an error); success codes return.
void vkCheck(VkResult result, const std::string& what);

}  // namespace kdar::vk
