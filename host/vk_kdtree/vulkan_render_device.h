// vulkan_render_device.h — VulkanRenderDevice: everything a render needs on one
// Vulkan device, for one scene: the context, the scene uploaded once, the trace
// kernel as an Integrand (random sampler: every sample traced on the device)
// and the kd-tree wave backend (stage 2 and reconstruction on the device).
//
// Stage 1 of the kd-tree sampler runs on the CPU (DESIGN.md §3) with the C++
// shared tracer, which `kdar crosscheck` proves bit-identical to the trace kernel;
// so a kd-tree render on lavapipe equals `--device cpu --tracer shared` bit for bit.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "kdar/integrand.h"
#include "kdar/render_space.h"
#include "scene/scene.h"
#include "vk/context.h"
#include "vk_kdtree/vulkan_wave_backend.h"

namespace kdar {

class VulkanRenderDevice {
public:
    // nullptr when no device fits the preference (the reason in *why). kdar::Error
    // for a scene the device cannot hold.
    static std::unique_ptr<VulkanRenderDevice> create(const Scene& scene, const RenderSpace& space, int width,
                                                      int height, std::uint32_t seed, vk::DevicePreference preference,
                                                      std::string* why, const VulkanWaveOptions& options = {},
                                                      unsigned ordinal = 0);
    // The same on a context the caller owns (tests: the fixture's, whose
    // validation messages they check); ctx must outlive the device.
    static std::unique_ptr<VulkanRenderDevice> onContext(vk::VulkanContext& ctx, const Scene& scene,
                                                         const RenderSpace& space, int width, int height,
                                                         std::uint32_t seed, const VulkanWaveOptions& options = {});
    ~VulkanRenderDevice();

    vk::VulkanContext& context();
    const Integrand& traceIntegrand();   // the trace kernel, serialised (its scene copy uploaded on first use)
    const Integrand& stage1Integrand();  // the C++ shared tracer (CPU)
    VulkanWaveBackend& waveBackend();

    struct State;

private:
    explicit VulkanRenderDevice(std::unique_ptr<State> s);
    std::unique_ptr<State> s_;
};

}  // namespace kdar
