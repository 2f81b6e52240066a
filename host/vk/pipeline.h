// pipeline.h — the immutable half of a Kernel, shared within one device (internal).
//
// Creating a compute pipeline is the slow part of a Kernel: lavapipe runs its
// NIR passes on every vkCreateComputePipelines, even when its disk cache holds
// the machine code (kd_trace: 0.37 s warm, 18 s cold). Every VulkanRenderDevice
// made on one context creates the same ~12 kernels, so DeviceState keeps each
// pipeline (module, set layout, pipeline layout, pipeline) once per key and
// Kernels share it; descriptor sets stay per Kernel (they name its buffers).
// The key is the SPIR-V's content, not its address: a blob made by a test may
// reuse the address of one that is gone.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <volk.h>

namespace kdar {
struct SpirvBlob;
}

namespace kdar::vk::detail {

struct DeviceState;

struct Pipeline {
    DeviceState* s = nullptr;
    std::string name;
    std::vector<std::uint32_t> code;  // the key, with the three below
    std::uint32_t bindings = 0;
    std::uint32_t pushBytes = 0;
    std::uint32_t localSizeX = 0;
    std::vector<std::uint32_t> specConstants;  // constant_id 1, 2, ...
    VkShaderModule module = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;

    Pipeline() = default;
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;
    ~Pipeline();
};

// The pipeline for (blob, bindings, pushBytes, localSizeX, specConstants) on
// this device: created on first use, then the same object. kdar::Error when
// the device cannot hold it (bindings, push-constant bytes, work-group width).
std::shared_ptr<const Pipeline> sharedPipeline(DeviceState& s, const SpirvBlob& blob, std::uint32_t bindings,
                                               std::uint32_t pushBytes, std::uint32_t localSizeX,
                                               const std::vector<std::uint32_t>& specConstants);

}  // namespace kdar::vk::detail
