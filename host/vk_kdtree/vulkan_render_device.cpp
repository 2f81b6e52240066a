// vulkan_render_device.cpp — see vulkan_render_device.h.
#include "vk_kdtree/vulkan_render_device.h"

#include <mutex>
#include <optional>

#include "tracer/gpu_scene.h"
#include "tracer/scene_integrand.h"
#include "vk_trace/vulkan_trace_path.h"

namespace kdar {

namespace {

// The trace kernel as an Integrand; samplers call evaluate() from several threads.
class TraceIntegrand final : public Integrand {
public:
    TraceIntegrand(vk::VulkanContext& ctx, const GpuScene& g, const RenderSpace& space) : space_(space), path_(ctx, g) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* points, std::size_t count, SampleValue* out) const override {
        std::lock_guard<std::mutex> lock(mutex_);
        path_.evaluate(points, count, out);
    }
    void evaluateRadiance(const float* points, std::size_t count, SampleValue* out) const override {
        std::lock_guard<std::mutex> lock(mutex_);
        path_.evaluate(points, count, out, false);
    }

private:
    RenderSpace space_;
    mutable std::mutex mutex_;
    mutable VulkanTracePath path_;
};

}  // namespace

// Members in destruction order: everything on the device dies before the context.
struct VulkanRenderDevice::State {
    std::optional<vk::VulkanContext> owned;
    vk::VulkanContext* ctx = nullptr;
    std::unique_ptr<Integrand> cpu;
    GpuScene gpuScene;  // kept for the trace integrand, which is uploaded on first use
    RenderSpace space;
    std::once_flag traceOnce;
    std::optional<TraceIntegrand> trace;
    std::optional<VulkanWaveBackend> backend;

    void upload(const Scene& scene, const RenderSpace& sp, int width, int height, std::uint32_t seed,
                const VulkanWaveOptions& options) {
        space = sp;
        gpuScene = buildGpuScene(scene, space, width, height, seed);
        backend.emplace(*ctx, gpuScene, options);
        cpu = makeSceneIntegrand(scene, space, TracerKind::Shared, width, height, seed);
    }
};

std::unique_ptr<VulkanRenderDevice> VulkanRenderDevice::create(const Scene& scene, const RenderSpace& space,
                                                               int width, int height, std::uint32_t seed,
                                                               vk::DevicePreference preference, std::string* why,
                                                               const VulkanWaveOptions& options, unsigned ordinal) {
    std::optional<vk::VulkanContext> ctx = vk::VulkanContext::create(preference, why, ordinal);
    if (!ctx) return nullptr;
    auto s = std::make_unique<State>();
    s->owned.emplace(std::move(*ctx));
    s->ctx = &*s->owned;
    s->upload(scene, space, width, height, seed, options);
    return std::unique_ptr<VulkanRenderDevice>(new VulkanRenderDevice(std::move(s)));
}

std::unique_ptr<VulkanRenderDevice> VulkanRenderDevice::onContext(vk::VulkanContext& ctx, const Scene& scene,
                                                                  const RenderSpace& space, int width, int height,
                                                                  std::uint32_t seed,
                                                                  const VulkanWaveOptions& options) {
    auto s = std::make_unique<State>();
    s->ctx = &ctx;
    s->upload(scene, space, width, height, seed, options);
    return std::unique_ptr<VulkanRenderDevice>(new VulkanRenderDevice(std::move(s)));
}

VulkanRenderDevice::VulkanRenderDevice(std::unique_ptr<State> s) : s_(std::move(s)) {}
VulkanRenderDevice::~VulkanRenderDevice() = default;

vk::VulkanContext& VulkanRenderDevice::context() { return *s_->ctx; }
const Integrand& VulkanRenderDevice::traceIntegrand() {
    State& s = *s_;
    std::call_once(s.traceOnce, [&s] { s.trace.emplace(*s.ctx, s.gpuScene, s.space); });
    return *s.trace;
}
const Integrand& VulkanRenderDevice::stage1Integrand() { return *s_->cpu; }
VulkanWaveBackend& VulkanRenderDevice::waveBackend() { return *s_->backend; }

}  // namespace kdar
