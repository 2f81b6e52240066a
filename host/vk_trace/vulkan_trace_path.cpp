// vulkan_trace_path.cpp — see vulkan_trace_path.h.
#include "vk_trace/vulkan_trace_path.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>

#include <fmt/format.h>

#include "kdar/error.h"
#include "tracer/gpu_scene.h"
#include "vk/buffer.h"
#include "vk/kernel.h"
#include "vk/recorder.h"
#include "vk/timer.h"
#include "vk_trace/scene_buffers.h"

namespace kdar {

namespace {

constexpr std::uint32_t kLocalSize = 64;        // trace_check.comp's local_size_x
constexpr std::uint32_t kResultFloats = 8;      // r g b depth vx vy 0 0 per sample
constexpr std::size_t kDefaultMaxBatch = 1u << 20;
constexpr std::uint32_t kBindings = 12;

// trace_check.comp's push-constant block (std430: two uvec4, two uint).
struct TracePush {
    std::uint32_t dimsA[4];  // index in a sample of x, y, t, u (TR_NONE: absent)
    std::uint32_t dimsB[4];  // v, ls, lt, unused
    std::uint32_t count;
    std::uint32_t D;
};
static_assert(sizeof(TracePush) == 40, "TracePush matches the GLSL block");

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string mib(std::uint64_t bytes) { return fmt::format("{:.1f} MiB ({} bytes)", bytes / 1048576.0, bytes); }

}  // namespace

struct VulkanTracePath::State {
    vk::VulkanContext* ctx = nullptr;
    std::uint64_t bindingLimit = 0;
    std::size_t maxBatch = 0;
    int D = 2;
    TracePush push{};
    std::optional<SceneBuffers> scene;           // bindings 0..8
    std::optional<vk::Buffer> samples, results;  // bindings 9, 10; grown on demand
    std::size_t capacity = 0;                    // samples the two buffers hold now
    std::optional<vk::Kernel> kernel;
    std::optional<vk::Recorder> recorder;
    std::optional<vk::Timer> timer;
    std::vector<float> staging;                  // one batch of results
    VulkanTraceStats stats;

    void ensureCapacity(std::size_t n) {
        if (n <= capacity) return;
        samples.reset();
        results.reset();
        samples.emplace(*ctx, std::uint64_t(n) * std::uint64_t(D) * sizeof(float), "trace samples");
        results.emplace(*ctx, std::uint64_t(n) * kResultFloats * sizeof(float), "trace results");
        kernel->bind(10, *samples);
        kernel->bind(11, *results);
        capacity = n;
    }
};

VulkanTracePath::VulkanTracePath(vk::VulkanContext& ctx, const GpuScene& g, const VulkanTraceOptions& options)
    : s_(std::make_unique<State>()) {
    State& s = *s_;
    s.ctx = &ctx;
    s.D = g.D;
    const vk::VulkanDeviceInfo& info = ctx.info();
    s.bindingLimit = info.maxStorageBufferRange;
    if (options.maxBindingBytes > 0) s.bindingLimit = std::min(s.bindingLimit, options.maxBindingBytes);

    // Batch: both per-sample bindings within the limit, the group count within
    // maxComputeWorkGroupCount[0], at most maxBatch.
    const std::uint64_t perSample = std::max<std::uint64_t>(std::uint64_t(g.D) * sizeof(float),
                                                            kResultFloats * sizeof(float));
    std::uint64_t batch = s.bindingLimit / perSample;
    batch = std::min<std::uint64_t>(batch, std::uint64_t(info.maxComputeWorkGroupCount[0]) * kLocalSize);
    batch = std::min<std::uint64_t>(batch, options.maxBatch > 0 ? options.maxBatch : kDefaultMaxBatch);
    if (batch == 0)
        throw Error(fmt::format("device {}: a binding limit of {} cannot hold one trace sample",
                                info.name, mib(s.bindingLimit)));
    s.maxBatch = std::size_t(batch);

    traceDims(g, s.push.dimsA, s.push.dimsB);
    s.push.D = std::uint32_t(g.D);
    s.scene.emplace(ctx, g, s.bindingLimit);

    s.kernel.emplace(ctx, "trace_check", kBindings, std::uint32_t(sizeof(TracePush)));
    s.scene->bind(*s.kernel, 0);
    s.recorder.emplace(ctx, "trace");
    s.timer.emplace(ctx, 4);
}

VulkanTracePath::VulkanTracePath(VulkanTracePath&&) noexcept = default;
VulkanTracePath& VulkanTracePath::operator=(VulkanTracePath&&) noexcept = default;
VulkanTracePath::~VulkanTracePath() = default;

void VulkanTracePath::evaluate(const float* points, std::size_t count, SampleValue* out) {
    State& s = *s_;
    s.ensureCapacity(std::min(count, s.maxBatch));
    for (std::size_t first = 0; first < count; first += s.maxBatch) {
        const std::size_t n = std::min(s.maxBatch, count - first);
        auto t0 = std::chrono::steady_clock::now();
        s.samples->upload(points + first * std::size_t(s.D), std::uint64_t(n) * std::uint64_t(s.D) * sizeof(float));
        s.stats.uploadMs += msSince(t0);

        TracePush push = s.push;
        push.count = std::uint32_t(n);
        const std::uint32_t groups = std::uint32_t((n + kLocalSize - 1) / kLocalSize);
        s.timer->begin(*s.recorder, "trace");
        s.recorder->dispatch(*s.kernel, &push, sizeof push, groups);
        s.timer->end(*s.recorder, "trace");
        s.recorder->submitAndWait();
        s.stats.submitMs += s.recorder->lastSubmitMs();
        for (const vk::StageTime& st : s.timer->results()) s.stats.traceMs += st.ms;

        t0 = std::chrono::steady_clock::now();
        s.staging.resize(n * kResultFloats);
        s.results->download(s.staging.data(), std::uint64_t(n) * kResultFloats * sizeof(float));
        for (std::size_t i = 0; i < n; ++i) {
            const float* r = &s.staging[i * kResultFloats];
            if (r[6] != 0.0f)
                throw Error(fmt::format("device {}: the trace kernel ran into the driver's loop limit (65535 loop "
                                        "iterations per SIMD batch) at sample {}: its result would be wrong; use "
                                        "--device cpu (docs/vulkan.md, \"lavapipe's loop limit\")",
                                        s.ctx->info().name, first + i));
            SampleValue& v = out[first + i];
            std::memcpy(v.rgb, r, 3 * sizeof(float));
            v.depth = r[3];
            v.velocity[0] = r[4];
            v.velocity[1] = r[5];
        }
        s.stats.downloadMs += msSince(t0);
        s.stats.samples += n;
        s.stats.batches += 1;
    }
}

std::size_t VulkanTracePath::batchCapacity() const { return s_->maxBatch; }
int VulkanTracePath::dimensions() const { return s_->D; }
const VulkanTraceStats& VulkanTracePath::stats() const { return s_->stats; }
const std::string& VulkanTracePath::deviceName() const { return s_->ctx->info().name; }

namespace {

// Members in destruction order: the path (buffers, kernel) dies before its context.
class VulkanIntegrand final : public Integrand {
public:
    VulkanIntegrand(vk::VulkanContext ctx, const Scene& scene, const RenderSpace& space, int width, int height,
                    std::uint32_t seed)
        : space_(space), ctx_(std::move(ctx)) {
        GpuScene g = buildGpuScene(scene, space, width, height, seed);
        path_.emplace(ctx_, g);
    }
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* points, std::size_t count, SampleValue* out) const override {
        std::lock_guard<std::mutex> lock(mutex_);
        path_->evaluate(points, count, out);
    }

private:
    RenderSpace space_;
    vk::VulkanContext ctx_;
    mutable std::mutex mutex_;
    mutable std::optional<VulkanTracePath> path_;
};

}  // namespace

std::unique_ptr<Integrand> makeVulkanIntegrand(const Scene& scene, const RenderSpace& space, int width, int height,
                                               std::uint32_t seed, vk::DevicePreference preference,
                                               std::string* notice) {
    std::string why;
    std::optional<vk::VulkanContext> ctx = vk::VulkanContext::create(preference, &why);
    if (!ctx) {
        if (notice) *notice = why;
        return nullptr;
    }
    if (notice) *notice = fmt::format("tracing on Vulkan device {}", ctx->info().name);
    return std::make_unique<VulkanIntegrand>(std::move(*ctx), scene, space, width, height, seed);
}

}  // namespace kdar
