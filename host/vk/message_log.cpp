// message_log.cpp — the debug-utils callback (see message_log.h).
#include "vk/message_log.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace kdar::vk {

namespace {
std::atomic<std::size_t> gProcessTotal{0};

VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                         VkDebugUtilsMessageTypeFlagsEXT type,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data,
                                         void* user) {
    // The loader's own warnings describe the environment, not kdar's API use
    // (e.g. "env var 'VK_INSTANCE_LAYERS' defined and adding layers"): not
    // counted. Its errors, and everything from layers, are.
    bool fromLoader = data && data->pMessageIdName && std::strcmp(data->pMessageIdName, "Loader Message") == 0;
    if (fromLoader && type == VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT &&
        severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)
        return VK_FALSE;
    std::string text = severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error: " : "warning: ";
    if (data && data->pMessageIdName) text += std::string(data->pMessageIdName) + ": ";
    if (data && data->pMessage) text += data->pMessage;
    // KDAR_VK_QUIET=1 keeps stderr clean where the log is inspected instead.
    if (!std::getenv("KDAR_VK_QUIET")) std::fprintf(stderr, "kdar: vulkan %s\n", text.c_str());
    static_cast<MessageLog*>(user)->add(std::move(text));
    return VK_FALSE;  // never abort the call: we report, the caller decides
}
}  // namespace

std::size_t MessageLog::processTotal() { return gProcessTotal.load(); }

void MessageLog::add(std::string message) {
    ++gProcessTotal;
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(std::move(message));
}

std::size_t MessageLog::count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.size();
}

std::vector<std::string> MessageLog::messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
}

void MessageLog::clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.clear();
}

VkDebugUtilsMessengerCreateInfoEXT MessageLog::messengerInfo() {
    VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                           VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    info.pfnUserCallback = &onMessage;
    info.pUserData = this;
    return info;
}

}  // namespace kdar::vk
