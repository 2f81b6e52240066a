// vulkan_wave_backend.cpp — see vulkan_wave_backend.h.
//
// Not included here: tracer/gpu_scene.h. It and kd_wave.h both include
// shaders/rng.h, each inside its own namespace; one translation unit can hold
// only one of them (the include guard). The scene goes through SceneBuffers.
#include "vk_kdtree/vulkan_wave_backend.h"

#include <algorithm>
#include <bit>
#include <optional>

#include <fmt/format.h>

#include "cpu_reference/kdtree/kd_wave.h"
#include "cpu_reference/kdtree/sobol_table.h"
#include "kdar/error.h"
#include "vk/buffer.h"
#include "vk/kernel.h"
#include "vk/recorder.h"
#include "vk/timer.h"
#include "vk_kdtree/device_wave.h"
#include "tracer/trace_features.h"
#include "vk_trace/scene_buffers.h"

namespace kdar {

namespace {

// Dispatches per command buffer, at most (each round: select, throw, the dart
// list, trace and the inserts).
constexpr std::uint32_t kDispatchesPerSubmit = 4096;
// Darts one kd_insert invocation inserts in order: a split sorts at most
// KD_LEAF_MAX coordinates per dimension tried, so 16 inserts stay far below
// lavapipe's 65535 loop iterations per invocation (the probe checks).
constexpr std::uint32_t kInsertChunk = 16;
// Direct darts (KD_FLAG_DIRECT, insert.h kdInsertDirect) neither descend nor
// split: a few dozen straight-line operations each, so one invocation takes a
// tree's whole round (up to 1024 darts: under 7 loop iterations each).
constexpr std::uint32_t kDirectInsertChunk = 1024;

// Stage 2 with direct darts (insert.h kdDirectDarts): kd_insert_direct's rounds.
bool directDarts(const kd::KdParams& p) { return (p.iq.w & KD_FLAG_DIRECT) != 0u && p.ir.w != 0u; }

std::uint32_t insertChunk(const kd::KdParams& p) { return directDarts(p) ? kDirectInsertChunk : kInsertChunk; }

// KT_LOOP_LIMIT bit b ↔ kernel name; the order of the KD_K_* bits in kdtree_abi.h.
// (The one-try and direct-dart kernels set their general kernel's bit.)
constexpr const char* kKernelOfBit[] = {"kd_select", "kd_throw/kd_throw_one", "kd_trace", "kd_insert/kd_insert_direct",
                                        "kd_noise",  "kd_splat_samples", "kd_splat_leaves", "kd_splat_pixels",
                                        "kd_gen_error/kd_gen_plan"};
static_assert(KD_K_SELECT == 1u << 0 && KD_K_THROW == 1u << 1 && KD_K_TRACE == 1u << 2 &&
              KD_K_INSERT == 1u << 3 && KD_K_NOISE == 1u << 4 && KD_K_SPLAT_SAMPLES == 1u << 5 &&
              KD_K_SPLAT_LEAVES == 1u << 6 && KD_K_SPLAT_PIXELS == 1u << 7 &&
                  KD_K_GENERATION == 1u << 8, "kKernelOfBit follows the KD_K_* bits");

// Rounds the wave still needs at least: the largest tree's darts left in its
// current generation in K-dart rounds, plus the round that finds it done.
std::uint64_t roundsStillNeeded(const kd::Wave& w) {
    const std::uint32_t K = w.params.ip.w;
    std::uint64_t most = 1;
    for (std::uint32_t t = 0; t < w.treeCount(); ++t) {
        const std::uint64_t left = w.field(t, KT_GEN_END) - std::min(w.field(t, KT_GEN_END), w.field(t, KT_OWN_DONE));
        most = std::max<std::uint64_t>(most, (left + K - 1) / K + 1);
    }
    return most;
}

// Some tree has darts left in a later generation (the host opens it).
bool anotherGeneration(const kd::Wave& w) {
    for (std::uint32_t t = 0; t < w.treeCount(); ++t)
        if (w.field(t, KT_OWN_DONE) < w.field(t, KT_BUDGET) && w.field(t, KT_GEN_SIZE) > 0) return true;
    return false;
}

}  // namespace

struct VulkanWaveBackend::State {
    vk::VulkanContext* ctx = nullptr;
    VulkanWaveOptions options;
    std::uint64_t bindingLimit = 0;
    std::uint32_t maxGroups = 0;
    SceneBuffers scene;
    std::optional<vk::Buffer> sobol;  // KD_B_SOBOL of every kd kernel but kd_trace (sobol_table.h): outlives them
    kd::KdTracePush tracePush{};
    std::optional<vk::Kernel> select, thr, thrOneTry, trace, traceList, insert, insertDirect, genError, genPlan, noise,
        splatSamples, splatLeaves, splatPixels;
    // The dart list (kdtree_abi.h KD_DLIST_*): kd_trace_list's output, the
    // entries and indirect group counts of kd_throw_one and kd_trace. Grown to a
    // round's segment; the darts it listed before a regrowth are kept in listedBefore.
    std::optional<vk::Buffer> dartList;
    std::uint64_t listedBefore = 0;
    std::uint64_t listedTraces = 0;  // indirect trace dispatches recorded
    std::uint32_t treeLocal = 32, listLocal = 64, traceLocal = 32;  // work-group widths (see the constructor)
    std::optional<vk::Recorder> rec;
    std::optional<vk::Timer> timer;
    DeviceWave wave;
    const kd::Wave* resident = nullptr;  // the host wave whose arrays the device holds
    std::map<std::string, double> deviceMs;
    std::map<std::string, double> kernelSec;  // options.timeEachKernel
    std::string stage;                        // the stage being recorded (its timer pair, or its kernels')
    std::vector<std::uint32_t> invocations;  // of every dispatch, in order (kdar bench)

    State(vk::VulkanContext& c, const GpuScene& g, std::uint64_t limit)
        : ctx(&c), bindingLimit(limit), scene(c, g, limit), wave(c) {}

    // count invocations of `kernel` from index `from`, split so that no dispatch
    // exceeds the group-count limit (run.y = first index of the part).
    void dispatchRange(vk::Kernel& kernel, kd::KdPush push, std::uint32_t count, std::uint32_t local,
                       std::uint64_t from = 0) {
        beginKernel(kernel);
        const std::uint64_t perDispatch = std::uint64_t(maxGroups) * local;
        for (std::uint64_t first = 0; first < count; first += perDispatch) {
            const std::uint32_t n = std::uint32_t(std::min<std::uint64_t>(perDispatch, count - first));
            push.run.x = n;
            push.run.y = std::uint32_t(from + first);
            rec->dispatch(kernel, &push, sizeof push, (n + local - 1) / local);
            invocations.push_back(n);
        }
        endKernel(kernel);
    }
    // kd_throw_one over the list's entries (kd_trace_list after kd_select).
    void dispatchListedThrow(kd::KdPush push) {
        beginKernel(*thrOneTry);
        push.run = kd::uvec4(0u, 0u, push.run.z, KD_LISTED);
        rec->dispatchIndirect(*thrOneTry, &push, sizeof push, *dartList, KD_DLIST_LIST_GROUPS * sizeof(std::uint32_t));
        endKernel(*thrOneTry);
    }
    // The list of slots first .. first+n-1 (emptied first): kd_trace_list.
    void dispatchList(kd::KdPush push, std::uint64_t first, std::uint32_t n) {
        rec->fill(*dartList, 0u, 0, 2 * sizeof(std::uint32_t));  // the count, kd_trace's groups x
        rec->fill(*dartList, 0u, KD_DLIST_LIST_GROUPS * sizeof(std::uint32_t), sizeof(std::uint32_t));
        rec->barrier("the dart list emptied -> kd_trace_list appends to it");
        push.run.w = listLocal;  // kd_throw_one's width: kd_trace_list counts its groups too
        dispatchRange(*traceList, push, n, listLocal, first);
    }
    // The list's entries only, as many groups as kd_trace_list counted.
    void dispatchListedTrace() {
        beginKernel(*trace);
        kd::KdTracePush p = tracePush;
        p.run.x = 0;
        p.run.y = 0;
        p.run.w |= KD_TRACE_LISTED;
        rec->dispatchIndirect(*trace, &p, sizeof p, *dartList, KD_DLIST_GROUPS * sizeof(std::uint32_t));
        ++listedTraces;
        endKernel(*trace);
    }
    // A list big enough for `slots` entries, bound where the kernels read it.
    void prepareDartList(std::uint64_t slots) {
        const std::uint64_t bytes = (KD_DLIST_HEAD + slots) * sizeof(std::uint32_t);
        if (dartList && dartList->size() >= bytes) return;
        listedBefore += listedSoFar();
        dartList.emplace(*ctx, bytes, "kd dart list");
        // The groups' y = z = 1 (VkDispatchIndirectCommand); the rest 0.
        const std::uint32_t init[KD_DLIST_HEAD] = {0u, 0u, 1u, 1u, 0u, 1u, 1u, 0u};
        dartList->upload(init, sizeof init);
        bindDartList();
    }
    // KD_B_DLIST of every kd kernel; sval's binding of kd_trace, which the
    // wave's binding (load) takes back, so this follows it.
    void bindDartList() {
        for (vk::Kernel* k : kdKernels()) k->bind(KD_B_DLIST, *dartList);
        trace->bind(KD_B_TRACE_DLIST, *dartList);
    }
    std::vector<vk::Kernel*> kdKernels() {  // all but kd_trace
        return {&*select, &*thr,      &*thrOneTry, &*traceList,    &*insert,      &*insertDirect, &*genError,
                &*genPlan, &*noise, &*splatSamples, &*splatLeaves, &*splatPixels};
    }
    std::uint64_t listedSoFar() const {
        if (!dartList) return 0;
        std::uint32_t total = 0;
        dartList->download(&total, sizeof total, KD_DLIST_TOTAL * sizeof(std::uint32_t));
        return total;
    }

    // A stage's device time: one timestamp pair around it, or (timeEachKernel)
    // one around each of its kernels' dispatches, named "stage/kernel". Both
    // are taken at the bottom of the pipe, so the kernels' pairs, separated by
    // barriers, add up to the stage's time (but for a fill between kernels).
    void beginStage(const char* name) {
        stage = name;
        if (!options.timeEachKernel) timer->begin(*rec, stage);
    }
    void endStage() {
        if (!options.timeEachKernel) timer->end(*rec, stage);
    }
    void beginKernel(const vk::Kernel& k) {
        if (options.timeEachKernel) timer->begin(*rec, stage + "/" + k.name());
    }
    void endKernel(const vk::Kernel& k) {
        if (options.timeEachKernel) timer->end(*rec, stage + "/" + k.name());
    }

    kd::KdPush pushFor(const kd::Wave& w) const {
        kd::KdPush p{};
        p.P = w.params;
        p.run = kd::uvec4(0u, 0u, w.treeCount(), 0u);
        return p;
    }

    void submit() {
        rec->submitAndWait();
        for (const vk::StageTime& st : timer->results()) {
            const std::size_t slash = st.name.find('/');
            deviceMs[st.name.substr(0, slash)] += st.ms;
            if (slash != std::string::npos) kernelSec[st.name.substr(slash + 1)] += st.ms / 1000.0;
        }
    }
    // Timestamp pairs one command buffer may need: a stage each, or a kernel each.
    std::uint32_t timerPairs() const { return options.timeEachKernel ? kDispatchesPerSubmit + 16u : 8u; }

    // A failure while recording or submitting leaves an open command buffer and
    // timer pair behind; start both afresh so the backend stays usable.
    void recover() {
        rec.emplace(*ctx, "kd waves");
        timer.emplace(*ctx, timerPairs());
        resident = nullptr;
    }

    // The shaders' loop-limit probe (shaders/kdtree/kd_loop_probe.glsl): a
    // kernel whose loops lavapipe cut short would leave wrong bits; fail instead.
    void checkLoopLimit(const kd::Wave& w, const char* stage) const {
        for (std::uint32_t t = 0; t < w.treeCount(); ++t) {
            const std::uint32_t bits = w.field(t, KT_LOOP_LIMIT);
            if (bits == 0) continue;
            std::string kernels;
            for (int b = 0; b < 9; ++b)
                if (bits & (1u << b)) kernels += std::string(kernels.empty() ? "" : ", ") + kKernelOfBit[b];
            throw Error(fmt::format(
                "device {}: {} of the {} stage ran into the driver's loop limit (65535 loop iterations per SIMD "
                "batch of invocations, over all its loops) in subspace {}: its result would be wrong. Use smaller "
                "subspaces (a smaller --u0, a larger --omega){}, or --device cpu (docs/vulkan.md, \"lavapipe's loop "
                "limit\")",
                ctx->info().name, kernels, stage, w.specs[t].subspace,
                (bits & (KD_K_THROW | KD_K_INSERT)) ? " or fewer darts per round (--darts)" : ""));
        }
    }

    void load(kd::Wave& w) {
        if (wave.load(w)) {
            for (vk::Kernel* k : kdKernels()) wave.bind(*k);
            wave.bind(*trace);
            bindDartList();
        }
        resident = &w;
    }
    // Whether a generation pass of wave w must run on the host: on lavapipe
    // (loop limit) when a tree's plan would loop more than about 40 000 times
    // (kdGenPlan: its nodes, D + 4 iterations per stratum).
    bool lavapipe = false;
    bool planOnHost(const kd::Wave& w) const {
        if (!lavapipe) return false;
        // Loop iterations per stratum: a leaf's D + 4; steered, a pixel's D + 4 and
        // the 32 of its cell's four planes (steer.h kdSteerBounds, kdPixelPlane),
        // over the Morton grid's powers of two (generation.h kdGenPlan).
        const bool steered = (w.params.iq.w & KD_FLAG_STEER) != 0u;
        for (std::uint32_t t = 0; t < w.treeCount(); ++t) {
            const std::uint64_t strata = steered ? std::bit_ceil(std::uint64_t(w.field(t, KT_PW))) * std::bit_ceil(std::uint64_t(w.field(t, KT_PH)))
                                                 : std::uint64_t(w.field(t, KT_NODE_COUNT));
            if (strata * (w.params.ip.x + 4u + (steered ? 32u : 0u)) > 40000u) return true;
        }
        return false;
    }
    void requireResident(const kd::Wave& w) const {
        if (resident != &w) throw Error("VulkanWaveBackend: a stage was called for a wave that was not built on it");
    }
    void syncIfAsked(kd::Wave& w) {
        if (options.syncEveryStage) wave.download(w);
    }

    template <class F>
    auto guarded(F&& f) {
        try {
            return f();
        } catch (...) {
            recover();
            throw;
        }
    }
};

VulkanWaveBackend::VulkanWaveBackend(vk::VulkanContext& ctx, const GpuScene& scene, const VulkanWaveOptions& options) {
    const vk::VulkanDeviceInfo& info = ctx.info();
    std::uint64_t limit = info.maxStorageBufferRange;
    if (options.maxBindingBytes > 0) limit = std::min(limit, options.maxBindingBytes);
    if (info.maxPushConstantsSize < sizeof(kd::KdPush))
        throw Error(fmt::format("device {}: maxPushConstantsSize {} is below the {} bytes the kd kernels need",
                                info.name, info.maxPushConstantsSize, sizeof(kd::KdPush)));
    s_ = std::make_unique<State>(ctx, scene, limit);
    State& s = *s_;
    s.options = options;
    s.maxGroups = info.maxComputeWorkGroupCount[0];
    if (options.maxGroupsX > 0) s.maxGroups = std::min(s.maxGroups, options.maxGroupsX);
    traceDims(scene, &s.tracePush.dimsA.x, &s.tracePush.dimsB.x);
    // Work-group widths. lavapipe ends a SIMD batch of invocations after 65535
    // loop iterations in total, over every loop of every lane (VULKAN-FACTS):
    // the per-tree and per-dart kd kernels run one invocation per batch there, so
    // the limit applies to one tree or dart. The per-sample and per-node kernels
    // (a kNN of at most KD_KNN_LEAVES leaves, one leaf's list) stay far below it
    // with a full batch of 8; so does one camera ray per trace lane, and a tree's
    // direct inserts (kd_insert_direct: at most 1024 darts of a few short loops
    // each, the lanes in lock step; 8 trees a batch made it 1.6x faster). Every
    // kernel checks with its probe. GPUs have no such limit: 32 or 64 lanes.
    s.lavapipe = info.isLavapipe();
    s.treeLocal = info.isLavapipe() ? 1u : 32u;
    s.listLocal = info.isLavapipe() ? 8u : 64u;
    s.traceLocal = KD_TRACE_LOCAL;  // VulkanTracePath's too
    const std::uint32_t pushBytes = sizeof(kd::KdPush);
    s.select.emplace(ctx, "kd_select", KD_KERNEL_BINDINGS, pushBytes, s.treeLocal);
    s.thr.emplace(ctx, "kd_throw", KD_KERNEL_BINDINGS, pushBytes, s.treeLocal);
    // With one try a dart does no distance search (a few bounded loops): a full
    // batch stays far below lavapipe's loop limit, as for the per-sample kernels.
    s.thrOneTry.emplace(ctx, "kd_throw_one", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    // The trace kernel compiled for what the scene uses (features.h): on
    // lavapipe 3-8x faster than the whole integrand.
    s.trace.emplace(ctx, "kd_trace", KD_TRACE_BINDINGS, std::uint32_t(sizeof(kd::KdTracePush)), s.traceLocal,
                    std::vector<std::uint32_t>{options.traceFeatures.value_or(traceFeatures(scene))});
    s.traceList.emplace(ctx, "kd_trace_list", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.insert.emplace(ctx, "kd_insert", KD_KERNEL_BINDINGS, pushBytes, s.treeLocal);
    s.insertDirect.emplace(ctx, "kd_insert_direct", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.genError.emplace(ctx, "kd_gen_error", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.genPlan.emplace(ctx, "kd_gen_plan", KD_KERNEL_BINDINGS, pushBytes, s.treeLocal);
    s.noise.emplace(ctx, "kd_noise", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.splatSamples.emplace(ctx, "kd_splat_samples", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.splatLeaves.emplace(ctx, "kd_splat_leaves", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.splatPixels.emplace(ctx, "kd_splat_pixels", KD_KERNEL_BINDINGS, pushBytes, s.listLocal);
    s.scene.bind(*s.trace, KD_B_SCENE);
    s.sobol.emplace(ctx, KD_SOBOL_TABLE_WORDS * sizeof(std::uint32_t), "kd Sobol directions");
    s.sobol->upload(kd::sobolDirections(), KD_SOBOL_TABLE_WORDS * sizeof(std::uint32_t));
    for (vk::Kernel* k : s.kdKernels()) k->bind(KD_B_SOBOL, *s.sobol);
    s.prepareDartList(0);
    s.rec.emplace(ctx, "kd waves");
    s.timer.emplace(ctx, s.timerPairs());
}

VulkanWaveBackend::~VulkanWaveBackend() = default;

std::string VulkanWaveBackend::name() const { return s_->ctx->info().name; }
std::uint64_t VulkanWaveBackend::maxBufferBytes() const { return s_->bindingLimit; }
const std::vector<std::uint32_t>& VulkanWaveBackend::dispatchInvocations() const { return s_->invocations; }
VulkanWaveBackend::TraceCounts VulkanWaveBackend::traceCounts() const {
    return {s_->listedBefore + s_->listedSoFar(), s_->listedTraces};
}
void VulkanWaveBackend::setSyncEveryStage(bool on) { s_->options.syncEveryStage = on; }

const std::map<std::string, double>& VulkanWaveBackend::kernelSeconds() const { return s_->kernelSec; }

double VulkanWaveBackend::deviceSeconds(const char* stage) const {
    auto it = s_->deviceMs.find(stage);
    return it == s_->deviceMs.end() ? 0.0 : it->second / 1000.0;
}

// The initial trees are built on the host (part of initialization, DESIGN.md
// §3): one invocation per tree would loop over all of a subspace's stage-1
// samples, past lavapipe's loop limit. Then the wave goes to the device (and,
// when syncing, comes back: the crosscheck then covers the upload path).
void VulkanWaveBackend::build(kd::Wave& w) {
    State& s = *s_;
    s.guarded([&] {
        kd::buildAll(w);
        s.load(w);
        s.syncIfAsked(w);
    });
}

kd::RoundStats VulkanWaveBackend::rounds(kd::Wave& w) {
    State& s = *s_;
    s.requireResident(w);
    return s.guarded([&] {
        const std::uint32_t T = w.treeCount(), K = w.params.ip.w;
        // The trace, and a one-try throw, run over the dart list of the round's
        // valid slots (kd_trace_list; a one-try throw keeps every selected dart,
        // so its list is made after kd_select and serves the trace too), in
        // segments of as many slots as one indirect dispatch of each can hold.
        const bool oneTry = w.params.iq.x == 1u;
        const std::uint64_t slots = std::uint64_t(T) * K;
        const std::uint64_t segment =
            std::uint64_t(s.maxGroups) * std::min(s.traceLocal, oneTry ? s.listLocal : s.traceLocal);
        const std::uint32_t segments = std::uint32_t((slots + segment - 1) / segment);
        s.prepareDartList(std::min(slots, segment));
        const std::uint32_t perRound =
            (oneTry ? 1u : 2u) + segments * (oneTry ? 3u : 2u) + (K + insertChunk(w.params) - 1) / insertChunk(w.params);
        const std::uint32_t perSubmit =
            std::max(1u, std::min(s.options.maxRoundsPerSubmit, kDispatchesPerSubmit / perRound));
        const kd::KdPush push = s.pushFor(w);
        const bool direct = directDarts(w.params);
        s.tracePush.run.z = K;  // kd_trace maps slot → tree for its loop-limit probe
        s.tracePush.run.w = kd::dartsReadMotion(w.params) ? 0u : KD_TRACE_NO_MOTION;  // as kd_rounds.cpp
        for (;;) {  // generations (generation.h): rounds until none throws, then the pass
            for (;;) {
                // As many rounds as the largest tree still needs at least (from the
                // descriptors), up to a command buffer's worth.
                const std::uint32_t batch = std::uint32_t(std::min<std::uint64_t>(roundsStillNeeded(w), perSubmit));
                s.beginStage("rounds");
                for (std::uint32_t r = 0; r < batch; ++r) {
                    s.dispatchRange(*s.select, push, T, s.treeLocal);
                    s.rec->barrier("kd_select filled the dart slots -> kd_throw(_one) and kd_trace_list read them");
                    if (!oneTry) {
                        s.dispatchRange(*s.thr, push, T * K, s.treeLocal);
                        s.rec->barrier("kd_throw wrote dart positions and flags -> kd_trace_list reads them");
                    }
                    for (std::uint64_t first = 0; first < slots; first += segment) {
                        s.dispatchList(push, first, std::uint32_t(std::min(segment, slots - first)));
                        s.rec->barrier("kd_trace_list wrote the dart list and its groups -> the listed kernels read them");
                        if (oneTry) {
                            s.dispatchListedThrow(push);
                            s.rec->barrier("kd_throw_one wrote dart positions -> kd_trace reads them");
                        }
                        s.dispatchListedTrace();
                        s.rec->barrier("kd_trace read the list and wrote dart values -> the next segment, kd_insert");
                    }
                    for (std::uint32_t k = 0; k < K; k += insertChunk(w.params)) {
                        const std::uint32_t n = std::min(insertChunk(w.params), K - k);
                        kd::KdPush pk = push;
                        pk.run.w = k | (n << 16);  // darts k .. k+n-1 of every tree
                        s.dispatchRange(direct ? *s.insertDirect : *s.insert, pk, T, direct ? s.listLocal : s.treeLocal);
                        s.rec->barrier(k + n < K ? "kd_insert of a chunk changed the trees -> the next chunk reads them"
                                                 : "kd_insert changed trees and descriptors -> the next kd_select");
                    }
                }
                s.endStage();
                s.submit();
                s.wave.downloadDescriptors(w);
                s.checkLoopLimit(w, "rounds");
                bool threw = false;  // a tree selected darts in the last round: it may go on
                for (std::uint32_t t = 0; t < T && !threw; ++t) threw = w.field(t, KT_ROUND_DARTS) > 0;
                if (!threw) break;
            }
            if (!anotherGeneration(w)) break;
            if (s.planOnHost(w)) {
                // lavapipe: kd_gen_plan walks all of a tree's strata in one invocation,
                // past the driver's loop limit from about 5000 strata (a subspace of
                // 5000 pixels, the default scene at 160x120). The host runs the same
                // pass (kd_generation.cpp) on the wave and gives it back: the same bits.
                s.wave.download(w);
                for (std::uint32_t t = 0; t < T; ++t) kd::generationPass(w, t);
                s.load(w);
                continue;
            }
            s.beginStage("generations");
            // One invocation per node slot, or steered per pixel record (kd_gen_error.comp).
            const bool steered = (w.params.iq.w & KD_FLAG_STEER) != 0u;
            s.dispatchRange(*s.genError, push, std::uint32_t(steered ? w.sspp.size() : w.nlo.size() / KD_MAXD), s.listLocal);
            s.rec->barrier("kd_gen_error wrote every stratum's error -> kd_gen_plan reads them");
            s.dispatchRange(*s.genPlan, push, T, s.treeLocal);
            s.rec->barrier("kd_gen_plan wrote plans and descriptors -> the next kd_select");
            s.endStage();
            s.submit();
            s.wave.downloadDescriptors(w);
            s.checkLoopLimit(w, "generation");
        }
        s.syncIfAsked(w);
        return kd::roundStats(w);
    });
}

void VulkanWaveBackend::noise(kd::Wave& w) {
    State& s = *s_;
    s.requireResident(w);
    s.guarded([&] {
        s.beginStage("noise");
        s.dispatchRange(*s.noise, s.pushFor(w), std::uint32_t(w.sflag.size()), s.listLocal);
        s.endStage();
        s.submit();
        s.wave.downloadDescriptors(w);
        s.checkLoopLimit(w, "noise");
        s.syncIfAsked(w);
    });
}

void VulkanWaveBackend::splat(kd::Wave& w) {
    State& s = *s_;
    s.requireResident(w);
    s.guarded([&] {
        const kd::KdPush push = s.pushFor(w);
        s.beginStage("splat");
        s.dispatchRange(*s.splatSamples, push, std::uint32_t(w.sflag.size()), s.listLocal);
        s.rec->fill(s.wave.buffer(KD_B_HEAPNODE), 0u);  // survivor counts start at 0 (all trees' node slots)
        s.rec->barrier("kd_splat_samples set the exponents' maxima; heapNode zeroed -> kd_splat_leaves");
        s.dispatchRange(*s.splatLeaves, push, std::uint32_t(w.nlo.size() / KD_MAXD), s.listLocal);  // node slots
        s.rec->barrier("kd_splat_leaves counted the survivors of every subtree -> kd_splat_pixels reads them");
        s.dispatchRange(*s.splatPixels, push, std::uint32_t(w.sspp.size()), s.listLocal);
        s.endStage();
        s.submit();
        s.wave.download(w);  // the host gathers the sub-images (and reads every array for stats)
        s.resident = nullptr;
        s.checkLoopLimit(w, "splat");
    });
}

}  // namespace kdar
