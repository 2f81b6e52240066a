// device_state.h — the heap-allocated core of a VulkanContext (internal).
//
// Buffers, kernels, recorders and timers keep a pointer to this state, not
// to the VulkanContext, so the context can be moved (e.g. out of a
// std::optional) while they live. They must still be destroyed before the
// context itself.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <volk.h>

#include "vk/device_info.h"
#include "vk/instance.h"
#include "vk/message_log.h"

namespace kdar::vk::detail {

struct Pipeline;

struct DeviceState {
    MessageLog log;    // first: outlives the instance whose messenger writes to it
    Instance instance;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    std::uint32_t queueFamily = 0;
    VolkDeviceTable vk{};  // device functions of THIS device (no global device pointers)
    VulkanDeviceInfo info;
    VkPhysicalDeviceMemoryProperties memory{};
    VkCommandPool oneShotPool = VK_NULL_HANDLE;  // staging copies (Buffer)
    double instanceMs = 0.0;
    double deviceMs = 0.0;
    // Every pipeline created on this device, shared by the Kernels that use it
    // (vk/pipeline.h); destroyed with the device.
    std::vector<std::shared_ptr<Pipeline>> pipelines;
    std::mutex pipelinesMutex;

    DeviceState() : instance(&log) {}
    DeviceState(const DeviceState&) = delete;
    DeviceState& operator=(const DeviceState&) = delete;
    ~DeviceState();

    // vkSetDebugUtilsObjectNameEXT when the extension is present; else nothing.
    void setName(VkObjectType type, std::uint64_t handle, const std::string& name) const;
    // A memory type allowed by typeBits with all of `want`; -1 when none.
    int findMemoryType(std::uint32_t typeBits, VkMemoryPropertyFlags want) const;
    // Records `record` into a fresh command buffer, submits it and waits.
    void submitOnce(const char* what, const std::function<void(VkCommandBuffer)>& record);
};

template <class Handle>
std::uint64_t handleBits(Handle h) {
    return std::uint64_t(reinterpret_cast<std::uintptr_t>(h));
}

}  // namespace kdar::vk::detail
