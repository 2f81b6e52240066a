// context.cpp — device choice and creation (see context.h), and the shared
// DeviceState helpers (names, memory types, one-shot submissions).
#include "vk/context.h"

#include <algorithm>

#include <chrono>
#include <utility>

#include "kdar/error.h"
#include "vk/check.h"
#include "vk/device_state.h"
#include "vk/pipeline.h"

namespace kdar::vk {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string foundList(const std::vector<VulkanDeviceInfo>& all) {
    std::string s;
    for (const VulkanDeviceInfo& d : all) s += (s.empty() ? "" : ", ") + d.name;
    return s;
}

// Index into `all` of the device to use, or -1 with *why set.
// The `ordinal`-th usable device of the preference, best kind first and in
// enumeration order within a kind (Lavapipe: every ordinal is the first one:
// several contexts on the CPU's one device, for tests of multi-device renders).
int chooseDevice(const std::vector<VulkanDeviceInfo>& all, DevicePreference pref, std::string* why, unsigned ordinal) {
    if (all.empty()) {
        *why = "no Vulkan device";
        return -1;
    }
    // Ranked kinds to try, best first.
    auto rank = [&](const VulkanDeviceInfo& d) -> int {
        switch (pref) {
            case DevicePreference::Gpu:
                return d.type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 0 : d.isGpu() ? 1 : -1;
            case DevicePreference::Lavapipe:
                return d.isLavapipe() ? 0 : -1;
            case DevicePreference::Auto:
                return d.type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 0 : d.isGpu() ? 1 : d.isLavapipe() ? 2 : -1;
            case DevicePreference::Cpu:
                return -1;
        }
        return -1;
    };
    std::vector<std::pair<int, size_t>> ranked;  // (rank, index) of the usable candidates
    std::string unusable;
    bool anyCandidate = false;
    for (size_t i = 0; i < all.size(); ++i) {
        int r = rank(all[i]);
        if (r < 0) continue;
        anyCandidate = true;
        if (!all[i].usable) {
            unusable += (unusable.empty() ? "" : "; ") + ("device " + all[i].name + " " + all[i].whyUnusable);
            continue;
        }
        ranked.emplace_back(r, i);
    }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    if (pref == DevicePreference::Lavapipe) ordinal = 0;
    if (ordinal < ranked.size()) return int(ranked[ordinal].second);
    if (!ranked.empty()) {
        *why = "device " + std::to_string(ordinal) + " of kind " + devicePreferenceName(pref) + " was asked for, and " +
               std::to_string(ranked.size()) + " usable one" + (ranked.size() == 1 ? " is" : "s are") +
               " present (found: " + foundList(all) + ")";
        return -1;
    }
    if (anyCandidate) *why = unusable;
    else if (pref == DevicePreference::Gpu) *why = "no GPU device (found: " + foundList(all) + ")";
    else if (pref == DevicePreference::Lavapipe) *why = "no lavapipe device (found: " + foundList(all) + ")";
    else *why = "no usable Vulkan device (found: " + foundList(all) + ")";
    return -1;
}

void createDevice(detail::DeviceState& s) {
    const VulkanDeviceInfo& d = s.info;
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue.queueFamilyIndex = uint32_t(d.computeQueueFamily);
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;

    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    f12.shaderBufferInt64Atomics = d.shaderBufferInt64Atomics;  // optional: no kernel needs int64
    f12.shaderSharedInt64Atomics = d.shaderSharedInt64Atomics;
    f12.scalarBlockLayout = d.scalarBlockLayout;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    features.pNext = &f12;
    features.features.shaderInt64 = d.shaderInt64;
    features.features.shaderFloat64 = d.shaderFloat64;

    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.pNext = &features;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue;
    vkCheck(vkCreateDevice(s.physical, &info, nullptr, &s.device), "vkCreateDevice(" + d.name + ")");
    volkLoadDeviceTable(&s.vk, s.device);
    s.queueFamily = uint32_t(d.computeQueueFamily);
    s.vk.vkGetDeviceQueue(s.device, s.queueFamily, 0, &s.queue);
    vkGetPhysicalDeviceMemoryProperties(s.physical, &s.memory);

    VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pool.queueFamilyIndex = s.queueFamily;
    vkCheck(s.vk.vkCreateCommandPool(s.device, &pool, nullptr, &s.oneShotPool), "vkCreateCommandPool");
    s.setName(VK_OBJECT_TYPE_DEVICE, detail::handleBits(s.device), "kdar device (" + d.name + ")");
    s.setName(VK_OBJECT_TYPE_QUEUE, detail::handleBits(s.queue), "kdar compute queue");
    s.setName(VK_OBJECT_TYPE_COMMAND_POOL, detail::handleBits(s.oneShotPool), "kdar one-shot pool");
}
}  // namespace

// ---- DeviceState -----------------------------------------------------------

namespace detail {

DeviceState::~DeviceState() {
    if (device) {
        vk.vkDeviceWaitIdle(device);
        pipelines.clear();  // Kernels are gone by now (they must not outlive the context)
        if (oneShotPool) vk.vkDestroyCommandPool(device, oneShotPool, nullptr);
        vk.vkDestroyDevice(device, nullptr);
    }
    // `instance` and then `log` are destroyed after this body, in that order.
}

void DeviceState::setName(VkObjectType type, std::uint64_t handle, const std::string& name) const {
    if (!instance.hasDebugUtils() || !vkSetDebugUtilsObjectNameEXT || !device) return;
    VkDebugUtilsObjectNameInfoEXT n{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    n.objectType = type;
    n.objectHandle = handle;
    n.pObjectName = name.c_str();
    vkSetDebugUtilsObjectNameEXT(device, &n);  // a failed name is not worth failing for
}

int DeviceState::findMemoryType(std::uint32_t typeBits, VkMemoryPropertyFlags want) const {
    for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
        if ((typeBits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) return int(i);
    return -1;
}

void DeviceState::submitOnce(const char* what, const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = oneShotPool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    vkCheck(vk.vkAllocateCommandBuffers(device, &alloc, &cmd), std::string("vkAllocateCommandBuffers(") + what + ")");
    VkFence fence = VK_NULL_HANDLE;
    auto cleanup = [&] {
        if (fence) vk.vkDestroyFence(device, fence, nullptr);
        vk.vkFreeCommandBuffers(device, oneShotPool, 1, &cmd);
    };
    try {
        setName(VK_OBJECT_TYPE_COMMAND_BUFFER, handleBits(cmd), what);
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vkCheck(vk.vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
        record(cmd);
        vkCheck(vk.vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        vkCheck(vk.vkCreateFence(device, &fi, nullptr, &fence), "vkCreateFence");
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        vkCheck(vk.vkQueueSubmit(queue, 1, &submit, fence), std::string("vkQueueSubmit(") + what + ")");
        vkCheck(vk.vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    } catch (...) {
        cleanup();
        throw;
    }
    cleanup();
}

}  // namespace detail

// ---- VulkanContext ---------------------------------------------------------

const char* devicePreferenceName(DevicePreference p) {
    switch (p) {
        case DevicePreference::Auto: return "auto";
        case DevicePreference::Gpu: return "gpu";
        case DevicePreference::Lavapipe: return "lavapipe";
        case DevicePreference::Cpu: return "cpu";
    }
    return "?";
}

std::optional<DevicePreference> parseDevicePreference(std::string_view t) {
    for (DevicePreference p : {DevicePreference::Auto, DevicePreference::Gpu, DevicePreference::Lavapipe,
                               DevicePreference::Cpu})
        if (t == devicePreferenceName(p)) return p;
    return std::nullopt;
}

std::optional<VulkanContext> VulkanContext::create(DevicePreference preference, std::string* whyNot,
                                                  unsigned ordinal) {
    std::string why;
    auto fail = [&](std::string w) -> std::optional<VulkanContext> {
        if (whyNot) *whyNot = std::move(w);
        return std::nullopt;
    };
    if (preference == DevicePreference::Cpu) return fail("the CPU reference was requested (--device cpu)");
    std::unique_ptr<detail::DeviceState> s;
    try {
        Clock::time_point t0 = Clock::now();
        s = std::make_unique<detail::DeviceState>();
        s->instanceMs = msSince(t0);

        uint32_t n = 0;
        vkCheck(vkEnumeratePhysicalDevices(s->instance.handle(), &n, nullptr), "vkEnumeratePhysicalDevices");
        std::vector<VkPhysicalDevice> handles(n);
        vkCheck(vkEnumeratePhysicalDevices(s->instance.handle(), &n, handles.data()), "vkEnumeratePhysicalDevices");
        std::vector<VulkanDeviceInfo> all;
        for (uint32_t i = 0; i < n; ++i) all.push_back(detail::describeDevice(handles[i]));
        int chosen = chooseDevice(all, preference, &why, ordinal);
        if (chosen < 0) return fail(why);
        s->physical = handles[size_t(chosen)];
        s->info = all[size_t(chosen)];
        t0 = Clock::now();
        createDevice(*s);
        s->deviceMs = msSince(t0);
    } catch (const Error& e) {
        return fail(e.what());
    }
    return VulkanContext(std::move(s));
}

VulkanContext VulkanContext::createOrThrow(DevicePreference preference) {
    std::string why;
    std::optional<VulkanContext> c = create(preference, &why);
    if (!c) throw Error(why);
    return std::move(*c);
}

VulkanContext::VulkanContext(std::unique_ptr<detail::DeviceState> s) : s_(std::move(s)) {}
VulkanContext::VulkanContext(VulkanContext&&) noexcept = default;
VulkanContext& VulkanContext::operator=(VulkanContext&&) noexcept = default;
VulkanContext::~VulkanContext() = default;

const VulkanDeviceInfo& VulkanContext::info() const { return s_->info; }
VkInstance VulkanContext::instance() const { return s_->instance.handle(); }
VkPhysicalDevice VulkanContext::physicalDevice() const { return s_->physical; }
VkDevice VulkanContext::device() const { return s_->device; }
VkQueue VulkanContext::queue() const { return s_->queue; }
std::uint32_t VulkanContext::queueFamily() const { return s_->queueFamily; }
const VolkDeviceTable& VulkanContext::vk() const { return s_->vk; }
std::size_t VulkanContext::validationMessageCount() const { return s_->log.count(); }
std::vector<std::string> VulkanContext::validationMessages() const { return s_->log.messages(); }
void VulkanContext::clearValidationMessages() { s_->log.clear(); }
bool VulkanContext::validationRequested() const { return s_->instance.validationRequested(); }
bool VulkanContext::hasDebugUtils() const { return s_->instance.hasDebugUtils(); }
void VulkanContext::setName(VkObjectType type, std::uint64_t handle, const std::string& name) const {
    s_->setName(type, handle, name);
}
double VulkanContext::instanceCreationMs() const { return s_->instanceMs; }
double VulkanContext::deviceCreationMs() const { return s_->deviceMs; }

}  // namespace kdar::vk
