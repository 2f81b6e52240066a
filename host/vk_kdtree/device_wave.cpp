// device_wave.cpp — see device_wave.h.
#include "vk_kdtree/device_wave.h"

#include <algorithm>
#include <string>

#include "cpu_reference/kdtree/kd_wave.h"
#include "vk/kernel.h"

namespace kdar {

DeviceWave::DeviceWave(vk::VulkanContext& ctx, kd::Wave& w) {
    std::vector<kd::WaveArray> arrays = w.arrays();
    buffers_.reserve(arrays.size());
    // Empty arrays (e.g. no pixels) still need a buffer to bind: 16 bytes, never read.
    for (const kd::WaveArray& a : arrays)
        buffers_.emplace_back(ctx, std::max<std::uint64_t>(a.bytes(), 16), std::string("kd ") + a.name);
    upload(w);
}

void DeviceWave::upload(kd::Wave& w) {
    std::vector<kd::WaveArray> arrays = w.arrays();
    for (std::size_t i = 0; i < arrays.size(); ++i)
        if (arrays[i].bytes() > 0) buffers_[i].upload(arrays[i].data, arrays[i].bytes());
}

void DeviceWave::download(kd::Wave& w) const {
    std::vector<kd::WaveArray> arrays = w.arrays();
    for (std::size_t i = 0; i < arrays.size(); ++i)
        if (arrays[i].bytes() > 0) buffers_[i].download(arrays[i].data, arrays[i].bytes());
}

void DeviceWave::downloadDescriptors(kd::Wave& w) const {
    buffers_[KD_B_TREE].download(w.tree.data(), w.tree.size() * sizeof(uint32_t));
}

void DeviceWave::bind(vk::Kernel& kernel) const {
    for (std::uint32_t b = 0; b < KD_BINDINGS; ++b) kernel.bind(b, buffers_[b]);
}

std::uint64_t DeviceWave::bytes() const {
    std::uint64_t b = 0;
    for (const vk::Buffer& buf : buffers_) b += buf.size();
    return b;
}

}  // namespace kdar
