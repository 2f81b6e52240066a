// vulkan_trace_path.h — the trace kernel (shaders/kd_trace.comp, the kd rounds'
// own, run on a list of points) on a Vulkan device: the GPU twin of the C++
// shared tracer + shading (TracerKind::Shared).
//
//   VulkanTracePath path(ctx, gpuScene);      // uploads the scene once
//   path.evaluate(points, count, values);     // count × D floats in, SampleValues out
//
// Scene buffers are uploaded once, each its own binding with a debug name
// ("scene header", "scene instances", ...). A scene buffer larger than the
// device's maxStorageBufferRange is a kdar::Error naming that buffer. Samples
// and results go through reusable buffers; evaluate() splits the points
// into batches so that neither binding exceeds that limit (nor the work group
// count limit, nor Options::maxBatch). Not thread-safe: one caller at a time
// (makeVulkanIntegrand serialises). docs/vulkan.md, section "Trace kernel".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kdar/integrand.h"
#include "kdar/render_space.h"
#include "scene/scene.h"
#include "vk/context.h"

namespace kdar {

struct GpuScene;

struct VulkanTraceOptions {
    // Most samples per dispatch (0: as many as the limits allow, capped at 2^20).
    std::size_t maxBatch = 0;
    // A binding limit below the device's (0: the device's maxStorageBufferRange);
    // lets tests exercise the limit checks and the batch split cheaply.
    std::uint64_t maxBindingBytes = 0;
    // kd_trace's scene features (shaders/tracer/features.h); unset: the scene's own.
    std::optional<std::uint32_t> traceFeatures;
};

// Times of all evaluate() calls so far (host wall time; trace = GPU timestamps
// when the queue has them, else 0).
struct VulkanTraceStats {
    std::size_t samples = 0;
    std::size_t batches = 0;
    double uploadMs = 0.0;    // points → samples buffer (host)
    double traceMs = 0.0;     // the dispatches (GPU timestamps)
    double submitMs = 0.0;    // submit + wait (host)
    double downloadMs = 0.0;  // results buffer → SampleValues (host)
};

class VulkanTracePath {
public:
    // Keeps a reference to ctx (which must outlive the path); copies what it
    // needs from `scene`. kdar::Error when a scene buffer exceeds the limit.
    VulkanTracePath(vk::VulkanContext& ctx, const GpuScene& scene, const VulkanTraceOptions& options = {});
    VulkanTracePath(VulkanTracePath&&) noexcept;
    VulkanTracePath& operator=(VulkanTracePath&&) noexcept;
    ~VulkanTracePath();

    // points: count × D coordinates in RenderSpace order (D of the GpuScene).
    // motion = false: the screen velocity is not computed (0; Integrand::evaluateRadiance).
    void evaluate(const float* points, std::size_t count, SampleValue* out, bool motion = true);

    std::size_t batchCapacity() const;   // samples per dispatch
    int dimensions() const;              // D
    const VulkanTraceStats& stats() const;
    const std::string& deviceName() const;

    struct State;

private:
    std::unique_ptr<State> s_;
};

// The scene integrand on a Vulkan device: owns its context and a
// VulkanTracePath, serialises evaluate() calls with a mutex (samplers call it
// from several threads). nullptr when no device fits the preference, with the
// reason in *notice; otherwise *notice names the device. kdar::Error for a
// scene the device cannot hold.
std::unique_ptr<Integrand> makeVulkanIntegrand(const Scene& scene, const RenderSpace& space, int width, int height,
                                               std::uint32_t seed, vk::DevicePreference preference,
                                               std::string* notice);

}  // namespace kdar
