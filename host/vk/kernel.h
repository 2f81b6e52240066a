// kernel.h — Kernel: one compute pipeline from an embedded SPIR-V blob.
//
// The layout is fixed by convention for every kdar kernel: set 0 holds
// `bindings` storage buffers at bindings 0..N-1, plus one push-constant range
// of `pushBytes` bytes (offset 0, compute stage).
//
// The pipeline itself is created once per device and shared by every Kernel
// of the same SPIR-V, layout and work-group width (vk/pipeline.h): a second
// VulkanRenderDevice on one context costs no compilation.
//
// bind() only records which buffer (range) goes where. The descriptor set is
// chosen when a Recorder dispatches the kernel: one set per distinct binding
// combination, created on first use and cached, so that re-binding between
// dispatches recorded into the same command buffer never rewrites a set the
// GPU still has to read (ping-pong buffers cost two sets, not a rewrite).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <volk.h>

namespace kdar {
struct SpirvBlob;
}

namespace kdar::vk {

class Buffer;
class VulkanContext;

class Kernel {
public:
    // By registry name (shaders/spirv_registry.h); kdar::Error when unknown.
    // localSizeX > 0: the value of specialization constant 0, which the kd
    // kernels use as local_size_x_id (0: no specialization, the shader's size).
    // specConstants[i]: the value of specialization constant i + 1 (kd_trace:
    // the scene's features, shaders/tracer/features.h); kernels share a
    // pipeline only with the same values.
    Kernel(VulkanContext& ctx, const char* spirvName, std::uint32_t bindings, std::uint32_t pushBytes,
           std::uint32_t localSizeX = 0, std::vector<std::uint32_t> specConstants = {});
    Kernel(VulkanContext& ctx, const SpirvBlob& blob, std::uint32_t bindings, std::uint32_t pushBytes,
           std::uint32_t localSizeX = 0, std::vector<std::uint32_t> specConstants = {});
    Kernel(Kernel&&) noexcept;
    Kernel& operator=(Kernel&&) noexcept;
    Kernel(const Kernel&) = delete;
    Kernel& operator=(const Kernel&) = delete;
    ~Kernel();

    // range = VK_WHOLE_SIZE: from offset to the end. kdar::Error when the
    // binding does not exist, the offset is misaligned
    // (minStorageBufferOffsetAlignment) or the range leaves the buffer.
    void bind(std::uint32_t binding, const Buffer& buffer, VkDeviceSize offset = 0,
              VkDeviceSize range = VK_WHOLE_SIZE);

    const std::string& name() const;
    std::uint32_t bindingCount() const;
    std::uint32_t pushConstantSize() const;
    VkPipeline pipeline() const;
    VkPipelineLayout layout() const;

    // The set for the current bindings (for Recorder). kdar::Error when a
    // binding was never bound.
    VkDescriptorSet descriptorSetForDispatch();
    std::size_t descriptorSetCount() const;  // sets created so far

    struct State;  // defined in kernel.cpp

private:
    std::unique_ptr<State> k_;
};

}  // namespace kdar::vk
