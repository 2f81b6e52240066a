// scene_buffers.h — SceneBuffers: the ten scene arrays of a GpuScene
// (shaders/tracer/scene_abi.h) uploaded once to a Vulkan device, each its own
// storage buffer with a debug name ("scene header", "scene instances", ...).
// Used by the trace kernel (VulkanTracePath, bindings 0..9) and the kd round
// kernel kd_trace (bindings KD_B_SCENE..+9).
//
// A scene array larger than `bindingLimit` is a kdar::Error naming it: the BVH
// and triangles are read through one binding each. Empty arrays are bound as one
// zeroed 16-byte element (never read: the counts say 0).
#pragma once

#include <cstdint>
#include <vector>

#include "vk/buffer.h"

namespace kdar {

struct GpuScene;
namespace vk {
class Kernel;
class VulkanContext;
}  // namespace vk

class SceneBuffers {
public:
    SceneBuffers(vk::VulkanContext& ctx, const GpuScene& scene, std::uint64_t bindingLimit);
    // Binds the eight buffers to firstBinding .. firstBinding + 7.
    void bind(vk::Kernel& kernel, std::uint32_t firstBinding) const;

private:
    std::vector<vk::Buffer> buffers_;
};

// The push-constant dims of the trace kernels: index in a sample of (x, y, t, u)
// and (v, ls, lt, TR_NONE), TR_NONE where the render space lacks the dimension.
void traceDims(const GpuScene& scene, std::uint32_t dimsA[4], std::uint32_t dimsB[4]);

}  // namespace kdar
