// vulkan_wave_backend.cpp — see vulkan_wave_backend.h.
#include "vk_kdtree/vulkan_wave_backend.h"

#include <algorithm>
#include <optional>

#include <fmt/format.h>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/error.h"
#include "vk/kernel.h"
#include "vk/recorder.h"
#include "vk/timer.h"
#include "vk_kdtree/device_wave.h"
#include "vk_trace/scene_buffers.h"

namespace kdar {

namespace {

// Not included here: tracer/gpu_scene.h. It and kd_wave.h both include
// shaders/rng.h, each inside its own namespace; one translation unit can hold
// only one of them (the include guard). The scene goes through SceneBuffers.
// Rounds of the second and later command buffers of a wave (the first one
// holds the estimate from the budgets).
constexpr std::uint32_t kTailRounds = 16;

}  // namespace

struct VulkanWaveBackend::State {
    vk::VulkanContext* ctx = nullptr;
    VulkanWaveOptions options;
    std::uint64_t bindingLimit = 0;
    std::uint32_t maxGroups = 0;
    std::optional<SceneBuffers> scene;
    kd::KdTracePush tracePush{};
    std::optional<vk::Kernel> select, thr, trace, insert, noise, splatSamples, splatLeaves, splatCells;
    std::uint32_t local = 32, sampleLocal = 64, traceLocal = 32;  // work-group widths (see the constructor)
    std::optional<vk::Recorder> rec;
    std::optional<vk::Timer> timer;
    std::optional<DeviceWave> wave;
    const kd::Wave* resident = nullptr;  // the host wave the device copy belongs to
    std::map<std::string, double> deviceMs;
    std::uint64_t submits = 0, dispatches = 0;

    void bindWave() {
        for (vk::Kernel* k : {&*select, &*thr, &*trace, &*insert, &*noise, &*splatSamples, &*splatLeaves, &*splatCells})
            wave->bind(*k);
    }

    // count invocations of `kernel` from index 0, split so that no dispatch
    // exceeds maxComputeWorkGroupCount[0] (run.y = first index of the part).
    void dispatchRange(vk::Kernel& kernel, kd::KdPush push, std::uint32_t count, std::uint32_t width = 0) {
        const std::uint32_t local = width ? width : this->local;
        const std::uint64_t perDispatch = std::uint64_t(maxGroups) * local;
        for (std::uint64_t first = 0; first < count; first += perDispatch) {
            const std::uint32_t n = std::uint32_t(std::min<std::uint64_t>(perDispatch, count - first));
            push.run.x = n;
            push.run.y = std::uint32_t(first);
            rec->dispatch(kernel, &push, sizeof push, (n + local - 1) / local);
            ++dispatches;
        }
    }
    void dispatchTrace(std::uint32_t slots) {
        const std::uint64_t perDispatch = std::uint64_t(maxGroups) * traceLocal;
        for (std::uint64_t first = 0; first < slots; first += perDispatch) {
            kd::KdTracePush p = tracePush;
            p.run.x = std::uint32_t(std::min<std::uint64_t>(perDispatch, slots - first));
            p.run.y = std::uint32_t(first);
            rec->dispatch(*trace, &p, sizeof p, (p.run.x + traceLocal - 1) / traceLocal);
            ++dispatches;
        }
    }

    kd::KdPush pushFor(const kd::Wave& w) const {
        kd::KdPush p{};
        p.P = w.params;
        p.run = kd::uvec4(0u, 0u, w.treeCount(), 0u);
        return p;
    }

    void submit() {
        rec->submitAndWait();
        ++submits;
        for (const vk::StageTime& st : timer->results()) deviceMs[st.name] += st.ms;
    }

    // The shaders' loop-limit probe (shaders/kdtree/kd_loop_probe.glsl): a
    // kernel whose loops lavapipe cut short would leave wrong bits; fail instead.
    void checkLoopLimit(kd::Wave& w, const char* stage) {
        static const char* names[] = {"kd_select", "kd_throw", "kd_trace", "kd_insert",
                                      "kd_noise", "kd_splat_samples", "kd_splat_leaves", "kd_splat_cells"};
        for (std::uint32_t t = 0; t < w.treeCount(); ++t) {
            const std::uint32_t bits = w.field(t, KT_LOOP_LIMIT);
            if (bits == 0) continue;
            std::string kernels;
            for (int b = 0; b < 8; ++b)
                if (bits & (1u << b)) kernels += std::string(kernels.empty() ? "" : ", ") + names[b];
            throw Error(fmt::format(
                "device {}: {} of the {} stage ran into the driver's loop limit (65535 iterations per "
                "invocation) in subspace {}: its result would be wrong. Use more, smaller subspaces (a smaller "
                "--u0, a larger --omega), fewer dart tries, or --device cpu (docs/vulkan.md, \"lavapipe's loop "
                "limit\")",
                ctx->info().name, kernels, stage, w.specs[t].subspace));
        }
    }

    void ensureResident(kd::Wave& w) {
        if (resident == &w && wave) return;
        wave.reset();
        wave.emplace(*ctx, w);
        bindWave();
        resident = &w;
    }
    void syncIfAsked(kd::Wave& w) {
        if (options.syncEveryStage) wave->download(w);
    }
};

VulkanWaveBackend::VulkanWaveBackend(vk::VulkanContext& ctx, const GpuScene& scene, const VulkanWaveOptions& options)
    : s_(std::make_unique<State>()) {
    State& s = *s_;
    s.ctx = &ctx;
    s.options = options;
    const vk::VulkanDeviceInfo& info = ctx.info();
    s.bindingLimit = info.maxStorageBufferRange;
    if (options.maxBindingBytes > 0) s.bindingLimit = std::min(s.bindingLimit, options.maxBindingBytes);
    s.maxGroups = info.maxComputeWorkGroupCount[0];
    if (info.maxPushConstantsSize < sizeof(kd::KdPush))
        throw Error(fmt::format("device {}: maxPushConstantsSize {} is below the {} bytes the kd kernels need",
                                info.name, info.maxPushConstantsSize, sizeof(kd::KdPush)));
    s.scene.emplace(ctx, scene, s.bindingLimit);
    traceDims(scene, &s.tracePush.dimsA.x, &s.tracePush.dimsB.x);
    // run.z (D) is not read by kd_trace: the dims say where each coordinate is.
    // Work-group widths. lavapipe ends a SIMD batch of invocations after 65535
    // loop iterations in total (VULKAN-FACTS), counted over all its lanes' loops:
    // the kd kernels run one invocation per batch there, so the limit applies to
    // one tree, dart or sample. GPUs have no such limit: 32 lanes.
    // The per-sample kernels (kNN of at most KD_KNN_LEAVES leaves, one leaf's
    // list) stay far below it with a full batch of 8.
    s.local = info.isLavapipe() ? 1u : 32u;
    s.sampleLocal = info.isLavapipe() ? 8u : 64u;
    s.traceLocal = 32u;  // the trace loop is bounded per ray (BVH depth × stack)
    const std::uint32_t pushBytes = sizeof(kd::KdPush);
    s.select.emplace(ctx, "kd_select", KD_BINDINGS, pushBytes, s.local);
    s.thr.emplace(ctx, "kd_throw", KD_BINDINGS, pushBytes, s.local);
    s.trace.emplace(ctx, "kd_trace", KD_TRACE_BINDINGS, std::uint32_t(sizeof(kd::KdTracePush)), s.traceLocal);
    s.insert.emplace(ctx, "kd_insert", KD_BINDINGS, pushBytes, s.local);
    s.noise.emplace(ctx, "kd_noise", KD_BINDINGS, pushBytes, s.sampleLocal);
    s.splatSamples.emplace(ctx, "kd_splat_samples", KD_BINDINGS, pushBytes, s.sampleLocal);
    s.splatLeaves.emplace(ctx, "kd_splat_leaves", KD_BINDINGS, pushBytes, s.sampleLocal);
    s.splatCells.emplace(ctx, "kd_splat_cells", KD_BINDINGS, pushBytes, s.local);
    s.scene->bind(*s.trace, KD_B_SCENE);
    s.rec.emplace(ctx, "kd waves");
    s.timer.emplace(ctx, 8);
}

VulkanWaveBackend::~VulkanWaveBackend() = default;

std::string VulkanWaveBackend::name() const { return s_->ctx->info().name; }
std::uint64_t VulkanWaveBackend::maxBufferBytes() const { return s_->bindingLimit; }
void VulkanWaveBackend::setSyncEveryStage(bool on) { s_->options.syncEveryStage = s_->options.syncEveryStage || on; }
std::uint64_t VulkanWaveBackend::submits() const { return s_->submits; }
std::uint64_t VulkanWaveBackend::dispatches() const { return s_->dispatches; }

double VulkanWaveBackend::deviceSeconds(const char* stage) const {
    auto it = s_->deviceMs.find(stage);
    return it == s_->deviceMs.end() ? 0.0 : it->second / 1000.0;
}

// The initial trees are built on the host (part of initialization, DESIGN.md
// §3): one invocation per tree would loop over all of a subspace's stage-1
// samples, past lavapipe's loop limit. Then the wave goes to the device.
void VulkanWaveBackend::build(kd::Wave& w) {
    State& s = *s_;
    kd::buildAll(w);
    s.resident = nullptr;
    s.ensureResident(w);
}

kd::RoundStats VulkanWaveBackend::rounds(kd::Wave& w) {
    State& s = *s_;
    s.ensureResident(w);
    const std::uint32_t T = w.treeCount(), K = w.params.ip.w;
    // First command buffer: as many rounds as the largest tree needs at least
    // (its budget and fake cap in K-dart rounds); then kTailRounds at a time.
    std::uint64_t estimate = 1;
    for (std::uint32_t t = 0; t < T; ++t)
        estimate = std::max<std::uint64_t>(
            estimate, (std::uint64_t(w.field(t, KT_BUDGET)) + w.field(t, KT_FAKE_CAP) + K - 1) / K + 1);
    // At most ~4096 dispatches per command buffer (each round: select, throw,
    // trace and K inserts).
    const std::uint32_t perSubmit =
        std::max(1u, std::min(s.options.maxRoundsPerSubmit, 4096u / (3u + K)));
    std::uint32_t batch = std::uint32_t(std::min<std::uint64_t>(estimate, perSubmit));
    const kd::KdPush push = s.pushFor(w);
    s.tracePush.run.z = K;  // kd_trace maps slot → tree for its loop-limit probe
    for (;;) {
        s.timer->begin(*s.rec, "rounds");
        for (std::uint32_t r = 0; r < batch; ++r) {
            s.dispatchRange(*s.select, push, T);
            s.rec->barrier("kd_select filled the dart slots and popped the heaps -> kd_throw reads them");
            s.dispatchRange(*s.thr, push, T * K);
            s.rec->barrier("kd_throw wrote dart positions and flags -> kd_trace reads them");
            s.dispatchTrace(T * K);
            s.rec->barrier("kd_trace wrote dart values -> kd_insert reads them");
            for (std::uint32_t k = 0; k < K; ++k) {
                kd::KdPush pk = push;
                pk.run.w = k;  // dart k of every tree
                s.dispatchRange(*s.insert, pk, T);
                s.rec->barrier(k + 1 < K ? "kd_insert of dart k changed the trees -> dart k+1 reads them"
                                         : "kd_insert changed trees, heaps and descriptors -> the next kd_select");
            }
        }
        s.timer->end(*s.rec, "rounds");
        s.submit();
        s.wave->downloadDescriptors(w);
        s.checkLoopLimit(w, "rounds");
        bool threw = false;  // a tree selected darts in the last round: it may go on
        for (std::uint32_t t = 0; t < T && !threw; ++t) threw = w.field(t, KT_ROUND_DARTS) > 0;
        if (!threw) break;
        batch = std::min(kTailRounds, perSubmit);
    }
    s.syncIfAsked(w);
    return kd::roundStats(w);
}

void VulkanWaveBackend::noise(kd::Wave& w) {
    State& s = *s_;
    s.ensureResident(w);
    s.timer->begin(*s.rec, "noise");
    s.dispatchRange(*s.noise, s.pushFor(w), std::uint32_t(w.sflag.size()), s.sampleLocal);
    s.timer->end(*s.rec, "noise");
    s.submit();
    s.wave->downloadDescriptors(w);
    s.checkLoopLimit(w, "noise");
    s.syncIfAsked(w);
}

void VulkanWaveBackend::splat(kd::Wave& w) {
    State& s = *s_;
    s.ensureResident(w);
    const kd::KdPush push = s.pushFor(w);
    s.timer->begin(*s.rec, "splat");
    s.dispatchRange(*s.splatSamples, push, std::uint32_t(w.sflag.size()), s.sampleLocal);
    s.rec->fill(s.wave->buffer(KD_B_HEAPNODE), 0u);  // survivor counts start at 0
    s.rec->barrier("kd_splat_samples set the exponents' maxima; heapNode zeroed -> kd_splat_leaves");
    s.dispatchRange(*s.splatLeaves, push, std::uint32_t(w.heapNode.size()), s.sampleLocal);
    s.rec->barrier("kd_splat_leaves counted the survivors of every subtree -> kd_splat_cells reads them");
    s.dispatchRange(*s.splatCells, push, std::uint32_t(w.heapNode.size()));
    s.timer->end(*s.rec, "splat");
    s.submit();
    s.wave->downloadDescriptors(w);
    s.checkLoopLimit(w, "splat");
    s.wave->download(w);  // the host gathers the sub-images (and reads every array for stats)
    s.wave.reset();
    s.resident = nullptr;
}

}  // namespace kdar
