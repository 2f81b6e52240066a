// device_wave.h — DeviceWave: the KD_BINDINGS arrays of a kd::Wave as Vulkan
// storage buffers, in binding order (kdtree_abi.h), each with a debug name
// ("kd spos", ...). One DeviceWave serves every wave of a render: a buffer is
// created again only when a wave needs more than it holds, so the kernels'
// cached descriptor sets stay valid from wave to wave. The planner already kept
// every array within maxStorageBufferRange (renderKdTree,
// WaveBackend::maxBufferBytes), so each array is one binding.
#pragma once

#include <cstdint>
#include <vector>

#include "vk/buffer.h"

namespace kdar {
namespace kd {
class Wave;
}
namespace vk {
class Kernel;
class VulkanContext;
}  // namespace vk

class DeviceWave {
public:
    explicit DeviceWave(vk::VulkanContext& ctx) : ctx_(&ctx) {}
    // Copies w's arrays to the device, growing buffers that are too small;
    // true when a buffer was (re)created and the kernels must bind again.
    bool load(kd::Wave& w);
    void download(kd::Wave& w) const;            // every array of w
    void downloadDescriptors(kd::Wave& w) const;  // the tree array only
    void bind(vk::Kernel& kernel) const;          // bindings 0 .. KD_BINDINGS-1
    vk::Buffer& buffer(std::uint32_t binding) { return buffers_[binding]; }

private:
    vk::VulkanContext* ctx_;
    std::vector<vk::Buffer> buffers_;
};

}  // namespace kdar
