// device_wave.cpp — see device_wave.h.
#include "vk_kdtree/device_wave.h"

#include <algorithm>
#include <string>

#include "cpu_reference/kdtree/kd_wave.h"
#include "vk/kernel.h"

namespace kdar {

bool DeviceWave::load(kd::Wave& w) {
    std::vector<kd::WaveArray> arrays = w.arrays();
    bool created = buffers_.empty();
    if (buffers_.empty()) buffers_.reserve(arrays.size());
    for (std::size_t i = 0; i < arrays.size(); ++i) {
        // Empty arrays (e.g. no pixels) still need a buffer to bind: 16 bytes, never read.
        const std::uint64_t need = std::max<std::uint64_t>(arrays[i].bytes(), 16);
        if (i < buffers_.size() && buffers_[i].size() >= need) continue;
        vk::Buffer b(*ctx_, need, std::string("kd ") + arrays[i].name);
        if (i < buffers_.size()) buffers_[i] = std::move(b);
        else buffers_.push_back(std::move(b));
        created = true;
    }
    for (std::size_t i = 0; i < arrays.size(); ++i)
        if (arrays[i].bytes() > 0) buffers_[i].upload(arrays[i].data, arrays[i].bytes());
    return created;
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

}  // namespace kdar
