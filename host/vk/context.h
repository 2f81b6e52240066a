// context.h — VulkanContext: one Vulkan 1.2 instance, one device, one compute
// queue (docs/vulkan.md).
//
// Device choice (DevicePreference):
//   Auto     — the first usable discrete GPU, else integrated/virtual GPU,
//              else lavapipe; none: the caller falls back to the CPU reference.
//   Gpu      — a GPU only (fails naming what was found, e.g. llvmpipe).
//   Lavapipe — Mesa's llvmpipe (driver MESA_LLVMPIPE) or any CPU-type device.
//   Cpu      — no Vulkan: create() returns nullopt ("CPU reference requested").
// Requirements: Vulkan 1.2, shaderInt64, shaderBufferInt64Atomics (fixed-point
// accumulation, DESIGN.md §5). shaderFloat64, shaderSharedInt64Atomics and
// scalarBlockLayout are enabled when present.
//
// Validation (instance.h): warnings and errors of the layer land in the
// context's message log; tests fail when validationMessageCount() != 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <volk.h>

#include "vk/device_info.h"

namespace kdar::vk {

enum class DevicePreference { Auto, Gpu, Lavapipe, Cpu };

const char* devicePreferenceName(DevicePreference p);  // "auto", "gpu", ...
std::optional<DevicePreference> parseDevicePreference(std::string_view text);

namespace detail {
struct DeviceState;
}

class VulkanContext {
public:
    // nullopt when no device fits; *whyNot (if given) then says why, e.g.
    // "no GPU device (found: llvmpipe (LLVM 15.0.6, 256 bits))". `ordinal` picks
    // the n-th usable device of the preference (several GPUs: one context each);
    // for Lavapipe every ordinal is the one CPU device.
    static std::optional<VulkanContext> create(DevicePreference preference, std::string* whyNot = nullptr,
                                               unsigned ordinal = 0);
    // The same, throwing kdar::Error with that message.
    static VulkanContext createOrThrow(DevicePreference preference);

    VulkanContext(VulkanContext&&) noexcept;
    VulkanContext& operator=(VulkanContext&&) noexcept;
    VulkanContext(const VulkanContext&) = delete;
    VulkanContext& operator=(const VulkanContext&) = delete;
    ~VulkanContext();

    const VulkanDeviceInfo& info() const;
    VkInstance instance() const;
    VkPhysicalDevice physicalDevice() const;
    VkDevice device() const;
    VkQueue queue() const;
    std::uint32_t queueFamily() const;
    const VolkDeviceTable& vk() const;  // this device's function table

    // Warnings and errors reported through VK_EXT_debug_utils since creation
    // (or since clearValidationMessages()).
    std::size_t validationMessageCount() const;
    std::vector<std::string> validationMessages() const;
    void clearValidationMessages();
    bool validationRequested() const;   // the validation layer was asked for
    bool hasDebugUtils() const;

    // Names an object for validation messages and debuggers (no-op without debug utils).
    void setName(VkObjectType type, std::uint64_t handle, const std::string& name) const;

    double instanceCreationMs() const;  // measured at create()
    double deviceCreationMs() const;

    detail::DeviceState& state() const { return *s_; }  // for Buffer, Kernel, Recorder, Timer

private:
    explicit VulkanContext(std::unique_ptr<detail::DeviceState> s);
    std::unique_ptr<detail::DeviceState> s_;
};

}  // namespace kdar::vk
