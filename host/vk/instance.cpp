// instance.cpp — instance creation with optional validation (see instance.h).
#include "vk/instance.h"

#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "kdar/error.h"
#include "vk/check.h"
#include "vk/loader.h"
#include "vk/message_log.h"

namespace kdar::vk {

namespace {
constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool envContains(const char* var, const char* word) {
    const char* v = std::getenv(var);
    return v && std::strstr(v, word) != nullptr;
}

bool hasInstanceExtension(const char* name) {
    uint32_t n = 0;
    if (vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr) != VK_SUCCESS) return false;
    std::vector<VkExtensionProperties> exts(n);
    if (vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data()) < 0) return false;
    for (const VkExtensionProperties& e : exts)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

bool hasLayer(const char* name) {
    uint32_t n = 0;
    if (vkEnumerateInstanceLayerProperties(&n, nullptr) != VK_SUCCESS) return false;
    std::vector<VkLayerProperties> layers(n);
    if (vkEnumerateInstanceLayerProperties(&n, layers.data()) < 0) return false;
    for (const VkLayerProperties& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}
}  // namespace

Instance::Instance(MessageLog* log) {
    std::string why;
    if (!loadVulkanLoader(&why)) throw Error(why);
    uint32_t version = loaderApiVersion();
    if (version < VK_API_VERSION_1_2)
        throw Error("Vulkan loader " + std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
                    std::to_string(VK_API_VERSION_MINOR(version)) + " is too old: kdar needs Vulkan 1.2");

    std::vector<const char*> extensions;
    debugUtils_ = hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debugUtils_) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    std::vector<const char*> layers;
    validation_ = envContains("VK_INSTANCE_LAYERS", kValidationLayer);
    const char* own = std::getenv("KDAR_VK_VALIDATION");
    if (own && std::strcmp(own, "1") == 0 && !validation_) {
        if (!hasLayer(kValidationLayer))
            throw Error("KDAR_VK_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not installed "
                        "(Debian: apt install vulkan-validationlayers)");
        layers.push_back(kValidationLayer);
        validation_ = true;
    }

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "kdar";
    app.pEngineName = "kdar";
    app.apiVersion = VK_API_VERSION_1_2;
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{};
    if (debugUtils_ && log) {
        // Chained: messages of vkCreateInstance/vkDestroyInstance are caught too.
        messengerInfo = log->messengerInfo();
        info.pNext = &messengerInfo;
    }
    vkCheck(vkCreateInstance(&info, nullptr, &instance_), "vkCreateInstance");
    // Instance-level pointers are the loader's trampolines, which dispatch on
    // the handle: valid for every instance, so several contexts can coexist.
    // Device-level functions go through each context's own VolkDeviceTable.
    volkLoadInstanceOnly(instance_);
    if (debugUtils_ && log) {
        VkResult r = vkCreateDebugUtilsMessengerEXT(instance_, &messengerInfo, nullptr, &messenger_);
        if (r != VK_SUCCESS) {
            reset();
            vkCheck(r, "vkCreateDebugUtilsMessengerEXT");
        }
    }
}

Instance::Instance(Instance&& o) noexcept
    : instance_(std::exchange(o.instance_, VK_NULL_HANDLE)),
      messenger_(std::exchange(o.messenger_, VK_NULL_HANDLE)),
      debugUtils_(o.debugUtils_),
      validation_(o.validation_) {}

Instance& Instance::operator=(Instance&& o) noexcept {
    if (this != &o) {
        reset();
        instance_ = std::exchange(o.instance_, VK_NULL_HANDLE);
        messenger_ = std::exchange(o.messenger_, VK_NULL_HANDLE);
        debugUtils_ = o.debugUtils_;
        validation_ = o.validation_;
    }
    return *this;
}

Instance::~Instance() { reset(); }

void Instance::reset() {
    if (messenger_) vkDestroyDebugUtilsMessengerEXT(instance_, messenger_, nullptr);
    if (instance_) vkDestroyInstance(instance_, nullptr);
    messenger_ = VK_NULL_HANDLE;
    instance_ = VK_NULL_HANDLE;
}

}  // namespace kdar::vk
