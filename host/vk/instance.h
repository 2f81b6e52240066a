// instance.h — a VkInstance (Vulkan 1.2, no window-system extensions) and
// its debug messenger.
//
// Validation is controlled from the environment: the loader honours
// VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation (and the layer reads
// VK_LAYER_ENABLES for synchronization / GPU-assisted validation);
// KDAR_VK_VALIDATION=1 asks for the same layer from inside kdar. When
// VK_EXT_debug_utils exists, a messenger forwards warnings and errors to a
// MessageLog, from vkCreateInstance on (it is chained into the create info).
#pragma once

#include <volk.h>

namespace kdar::vk {

class MessageLog;

class Instance {
public:
    // Throws kdar::Error ("no Vulkan loader", "Vulkan loader 1.1 is too old").
    // log may be null (no messenger); it must outlive the Instance.
    explicit Instance(MessageLog* log);
    Instance(Instance&& other) noexcept;
    Instance& operator=(Instance&& other) noexcept;
    Instance(const Instance&) = delete;
    Instance& operator=(const Instance&) = delete;
    ~Instance();

    VkInstance handle() const { return instance_; }
    bool hasDebugUtils() const { return debugUtils_; }
    // True when kdar itself enabled VK_LAYER_KHRONOS_validation or the
    // environment names it in VK_INSTANCE_LAYERS.
    bool validationRequested() const { return validation_; }

private:
    void reset();

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    bool debugUtils_ = false;
    bool validation_ = false;
};

}  // namespace kdar::vk
