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
#include "tracer/trace_features.h"
#include "vk_trace/scene_buffers.h"

// The kd kernels' ABI (binding numbers, KdTracePush), in the namespace where
// gpu_scene.h put the GLSL types it is written in. (Not cpu_reference's
// kernels.h: its namespace kd holds a second shaders/rng.h, which one
// translation unit cannot have with gpu_scene.h's: the include guard.)
namespace kdar::shader {
#include "shaders/kdtree/kdtree_abi.h"
}  // namespace kdar::shader

namespace kdar {

namespace {

// kd_trace.comp at the kd rounds' work-group width, so that both share one
// pipeline and one lavapipe compilation.
constexpr std::uint32_t kLocalSize = KD_TRACE_LOCAL;
constexpr std::uint32_t kSlotFloats = KD_MAXD;  // dpos: KD_MAXD floats a slot
constexpr std::uint32_t kSlotWords = 4;         // ddat, dval, daux: 4 words a slot
constexpr std::size_t kDefaultMaxBatch = 1u << 20;

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string mib(std::uint64_t bytes) { return fmt::format("{:.1f} MiB ({} bytes)", bytes / 1048576.0, bytes); }

}  // namespace

// The kd rounds' trace kernel on a batch of samples: the batch is the dart slots
// 0..n-1 (all valid) of one tree, whose record holds the loop-limit probe's
// flag. The other kd buffers are not read: one small buffer stands for them all.
struct VulkanTracePath::State {
    vk::VulkanContext* ctx = nullptr;
    std::uint64_t bindingLimit = 0;
    std::size_t maxBatch = 0;
    int D = 2;
    shader::KdTracePush push{};
    std::optional<SceneBuffers> scene;                    // KD_B_SCENE ..
    std::optional<vk::Buffer> unused, tree;               // the kd bindings kd_trace does not read; one tree record
    std::optional<vk::Buffer> dpos, ddat, dval, daux;     // grown on demand
    std::size_t capacity = 0;                             // slots the four buffers hold now
    std::optional<vk::Kernel> kernel;
    std::optional<vk::Recorder> recorder;
    std::optional<vk::Timer> timer;
    std::vector<float> packed;                            // one batch of points, KD_MAXD a slot
    std::vector<float> values, aux;                       // one batch of results
    VulkanTraceStats stats;

    void ensureCapacity(std::size_t n) {
        if (n <= capacity) return;
        dpos.reset();
        ddat.reset();
        dval.reset();
        daux.reset();
        const std::uint64_t slots = n;
        dpos.emplace(*ctx, slots * kSlotFloats * sizeof(float), "trace samples");
        ddat.emplace(*ctx, slots * kSlotWords * sizeof(std::uint32_t), "trace slot flags");
        dval.emplace(*ctx, slots * kSlotWords * sizeof(float), "trace values");
        daux.emplace(*ctx, slots * kSlotWords * sizeof(float), "trace depth and velocity");
        std::vector<std::uint32_t> flags(n * kSlotWords, 0u);
        for (std::size_t i = 0; i < n; ++i) flags[i * kSlotWords + 1] = KD_D_VALID;
        ddat->upload(flags.data(), flags.size() * sizeof(std::uint32_t));
        kernel->bind(KD_B_DPOS, *dpos);
        kernel->bind(KD_B_DDAT, *ddat);
        kernel->bind(KD_B_DVAL, *dval);
        kernel->bind(KD_B_DAUX, *daux);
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

    // Batch: every per-slot binding within the limit (dpos, KD_MAXD floats a
    // slot, is the largest), the group count within maxComputeWorkGroupCount[0],
    // at most maxBatch.
    const std::uint64_t perSample = std::max<std::uint64_t>(kSlotFloats, kSlotWords) * sizeof(float);
    std::uint64_t batch = s.bindingLimit / perSample;
    batch = std::min<std::uint64_t>(batch, std::uint64_t(info.maxComputeWorkGroupCount[0]) * kLocalSize);
    batch = std::min<std::uint64_t>(batch, options.maxBatch > 0 ? options.maxBatch : kDefaultMaxBatch);
    if (batch == 0)
        throw Error(fmt::format("device {}: a binding limit of {} cannot hold one trace sample",
                                info.name, mib(s.bindingLimit)));
    s.maxBatch = std::size_t(batch);

    traceDims(g, &s.push.dimsA.x, &s.push.dimsB.x);
    s.push.run.w = KD_TRACE_RAW;
    s.scene.emplace(ctx, g, s.bindingLimit);

    s.kernel.emplace(ctx, "kd_trace", KD_TRACE_BINDINGS, std::uint32_t(sizeof(shader::KdTracePush)), kLocalSize,
                     std::vector<std::uint32_t>{options.traceFeatures.value_or(traceFeatures(g))});
    s.scene->bind(*s.kernel, KD_B_SCENE);
    s.unused.emplace(ctx, 16, "trace: kd buffers not read");
    s.tree.emplace(ctx, KD_TREE_U * sizeof(std::uint32_t), "trace tree record");
    for (std::uint32_t b = 0; b < KD_BINDINGS; ++b) s.kernel->bind(b, *s.unused);
    s.kernel->bind(KD_B_TREE, *s.tree);
    s.recorder.emplace(ctx, "trace");
    s.timer.emplace(ctx, 4);
}

VulkanTracePath::VulkanTracePath(VulkanTracePath&&) noexcept = default;
VulkanTracePath& VulkanTracePath::operator=(VulkanTracePath&&) noexcept = default;
VulkanTracePath::~VulkanTracePath() = default;

void VulkanTracePath::evaluate(const float* points, std::size_t count, SampleValue* out, bool motion) {
    State& s = *s_;
    s.ensureCapacity(std::min(count, s.maxBatch));
    const std::size_t D = std::size_t(s.D);
    for (std::size_t first = 0; first < count; first += s.maxBatch) {
        const std::size_t n = std::min(s.maxBatch, count - first);
        auto t0 = std::chrono::steady_clock::now();
        s.packed.assign(n * kSlotFloats, 0.0f);
        for (std::size_t i = 0; i < n; ++i)
            std::memcpy(&s.packed[i * kSlotFloats], points + (first + i) * D, D * sizeof(float));
        s.dpos->upload(s.packed.data(), s.packed.size() * sizeof(float));
        s.stats.uploadMs += msSince(t0);

        shader::KdTracePush push = s.push;
        push.run.w = KD_TRACE_RAW | (motion ? 0u : KD_TRACE_NO_MOTION);
        push.run.x = std::uint32_t(n);
        push.run.z = std::uint32_t(n);  // one tree: its record carries the loop-limit flag
        const std::uint32_t groups = std::uint32_t((n + kLocalSize - 1) / kLocalSize);
        s.recorder->fill(*s.tree, 0u);
        s.recorder->barrier("trace tree record zeroed -> kd_trace reads KT_ZERO, sets KT_LOOP_LIMIT");
        s.timer->begin(*s.recorder, "trace");
        s.recorder->dispatch(*s.kernel, &push, sizeof push, groups);
        s.timer->end(*s.recorder, "trace");
        s.recorder->submitAndWait();
        s.stats.submitMs += s.recorder->lastSubmitMs();
        for (const vk::StageTime& st : s.timer->results()) s.stats.traceMs += st.ms;

        t0 = std::chrono::steady_clock::now();
        std::uint32_t loopLimit = 0;
        s.tree->download(&loopLimit, sizeof loopLimit, KT_LOOP_LIMIT * sizeof(std::uint32_t));
        if (loopLimit != 0)
            throw Error(fmt::format("device {}: the trace kernel ran into the driver's loop limit (65535 loop "
                                    "iterations per SIMD batch) in samples {}..{}: their results would be wrong; use "
                                    "--device cpu (docs/vulkan.md, \"lavapipe's loop limit\")",
                                    s.ctx->info().name, first, first + n - 1));
        s.values.resize(n * kSlotWords);
        s.aux.resize(n * kSlotWords);
        s.dval->download(s.values.data(), s.values.size() * sizeof(float));
        s.daux->download(s.aux.data(), s.aux.size() * sizeof(float));
        for (std::size_t i = 0; i < n; ++i) {
            SampleValue& v = out[first + i];
            std::memcpy(v.rgb, &s.values[i * kSlotWords], 3 * sizeof(float));
            v.depth = s.aux[i * kSlotWords + 0];
            v.velocity[0] = s.aux[i * kSlotWords + 1];
            v.velocity[1] = s.aux[i * kSlotWords + 2];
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
    void evaluateRadiance(const float* points, std::size_t count, SampleValue* out) const override {
        std::lock_guard<std::mutex> lock(mutex_);
        path_->evaluate(points, count, out, false);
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
