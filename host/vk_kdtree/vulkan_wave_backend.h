// vulkan_wave_backend.h — VulkanWaveBackend: stage 2 and reconstruction of the
// kd-tree sampler as Vulkan compute (shaders/kd_*.comp), bit-identical to the
// CPU reference on lavapipe (docs/vulkan.md, "kd-tree kernels").
//
// Per wave: kdBuild on the host, upload (DeviceWave, reused across waves); then
// lock-step rounds — kd_select (per tree) → kd_throw (per dart slot) → kd_trace
// (per slot, the shared tracer over the scene uploaded once) → kd_insert (per
// tree, one dispatch per dart) — recorded many rounds per command buffer, each
// dispatch separated by one named barrier; after each command buffer the tree
// descriptors are read back, and the rounds stop when no tree selected a dart in
// the last round (extra rounds are no-ops, so the batch size never changes a
// bit); kd_noise (per sample slot); kd_splat_samples → kd_splat_leaves →
// kd_splat_pixels (one invocation per sub-image pixel); download. Timestamps per stage. After a
// failure the backend starts its command buffer afresh and can be used again.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kdar/wave_backend.h"
#include "vk/context.h"

namespace kdar {

struct GpuScene;

struct VulkanWaveOptions {
    bool syncEveryStage = false;  // copy the wave back after every stage (crosscheck, --validate)
    std::uint32_t maxRoundsPerSubmit = 1024;  // rounds recorded into one command buffer
    std::uint64_t maxBindingBytes = 0;        // 0: the device's maxStorageBufferRange
    std::uint32_t maxGroupsX = 0;             // 0: maxComputeWorkGroupCount[0] (tests split dispatches)
    // A timestamp pair around every kernel's dispatches (kdar bench --devices
    // --kernel-times): kernelSeconds() per kernel; the stages still add up.
    bool timeEachKernel = false;
    // kd_trace's scene features (shaders/tracer/features.h); unset: the
    // scene's own (tracer/trace_features.h). Tests set a wrong one to show
    // that the specialization removes code.
    std::optional<std::uint32_t> traceFeatures;
};

class VulkanWaveBackend final : public WaveBackend {
public:
    // ctx must outlive the backend; the scene is uploaded once.
    VulkanWaveBackend(vk::VulkanContext& ctx, const GpuScene& scene, const VulkanWaveOptions& options = {});
    ~VulkanWaveBackend() override;

    std::string name() const override;
    std::uint64_t maxBufferBytes() const override;
    void build(kd::Wave& w) override;
    kd::RoundStats rounds(kd::Wave& w) override;
    void noise(kd::Wave& w) override;
    void splat(kd::Wave& w) override;
    double deviceSeconds(const char* stage) const override;
    // GPU time per kernel name so far (only with VulkanWaveOptions::timeEachKernel).
    const std::map<std::string, double>& kernelSeconds() const;
    // Invocations of every kd dispatch recorded so far, in order (kdar bench
    // --devices: how full a dispatch keeps a GPU).
    const std::vector<std::uint32_t>& dispatchInvocations() const;
    // The rounds' trace so far: the darts it ran from the dart list (the valid
    // slots only) and its indirect dispatches (one per round and segment;
    // not in dispatchInvocations, whose counts the host knows).
    struct TraceCounts {
        std::uint64_t listedDarts = 0;
        std::uint64_t dispatches = 0;
    };
    TraceCounts traceCounts() const;

    void setSyncEveryStage(bool on) override;

    struct State;

private:
    std::unique_ptr<State> s_;
};

}  // namespace kdar
