// device_wave.h — DeviceWave: the KD_BINDINGS arrays of one kd::Wave as Vulkan
// storage buffers, in binding order (kdtree_abi.h), each with a debug name
// ("kd spos", ...). Created from a wave (sizes and contents uploaded), copied
// back with download(). The planner already kept every array within
// maxStorageBufferRange (renderKdTree, WaveBackend::maxBufferBytes), so each
// array is one binding.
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
    DeviceWave(vk::VulkanContext& ctx, kd::Wave& w);
    void upload(kd::Wave& w);
    void download(kd::Wave& w) const;            // every array
    void downloadDescriptors(kd::Wave& w) const;  // the tree array only
    void bind(vk::Kernel& kernel) const;          // bindings 0 .. KD_BINDINGS-1
    std::uint64_t bytes() const;
    vk::Buffer& buffer(std::uint32_t binding) { return buffers_[binding]; }

private:
    std::vector<vk::Buffer> buffers_;
};

}  // namespace kdar
