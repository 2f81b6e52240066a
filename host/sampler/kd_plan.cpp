// kd_plan.cpp — see kd_plan.h. Moved out of kdtree_sampler.cpp unchanged in
// substance: the waves are now planned over any ascending list of subspace ids
// (one worker's share), not only over all of them.
#include "sampler/kd_plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/bytes.h"
#include "kdar/error.h"
#include "sampler/accuracy_shadow.h"
#include "sampler/validate_tree.h"

namespace kdar::sampler {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::size_t pixelsSpanned(float lo, float hi, int res) {
    return std::size_t(std::ceil(hi * float(res)) - std::floor(lo * float(res)));
}

// The capacities and bytes of a planned subspace at K darts per round (the
// round's dart slots and scratch, and the stored darts, grow with K).
void sizeSubspace(PlannedSubspace& out, const KdPlan& plan, const SamplerSettings& s, uint32_t K) {
    const int D = plan.cfg.D, W = s.width, H = s.height;
    kd::TreeSpec& sp = out.spec;
    // Stage-2 darts are stored unless they go straight to their pixels (kd_config.h);
    // --mem pays for what the render needs, the accuracy shadow's kept records
    // come on top (so the waves, and the refusals, are the same with it).
    const uint32_t paidCap = uint32_t(out.initial.size()) + (directStage2(s) ? 1u : sp.budget + K);
    sp.sampleCap = uint32_t(out.initial.size()) + (storesStage2Samples(s) ? sp.budget + K : 1u);
    // Splits by count (of the initial samples only when the darts are not linked),
    // plus the cuts at pixel boundaries of the extended box (kdPixelSplit; none
    // when steered: its strata are pixels, not nodes, steer.h).
    const std::size_t cuts = steeredStage2(s) ? 0u
                                              : pixelsSpanned(sp.rootLo[0], sp.rootHi[0], W) *
                                                    pixelsSpanned(sp.rootLo[1], sp.rootHi[1], H);
    const uint32_t splitting = directStage2(s) ? uint32_t(out.initial.size()) + 1u : sp.sampleCap;
    sp.nodeCap = uint32_t(kd::nodeCapacity(splitting, uint32_t(s.u2)) + 2 * cuts);
    // The tree's arrays, and its share of the round scratch (K points and values
    // of the evaluation batch) that the peak counts too.
    out.bytes = kd::treeBytes(paidCap, sp.nodeCap, K, size_t(sp.pw) * sp.ph, s.dartTries > 1) +
                size_t(K) * (D + 8) * sizeof(float);
}

// Subspace i's boxes, stage-1 samples and pixels, sized at the plan's K.
PlannedSubspace planSubspace(const KdPlan& plan, const SamplerSettings& s, size_t i, AccuracyShadow* shadow) {
    const int D = plan.cfg.D, W = s.width, H = s.height;
    const Subspace& sub = plan.s1.subspaces[i];
    PlannedSubspace out;
    kd::TreeSpec& sp = out.spec;
    sp.subspace = uint32_t(i);
    sp.budget = uint32_t(sub.budget);
    float ext = 0.0f;
    if (s.borderExtension) {
        ext = kd::kdExp2(kd::kdLog2Radius(sub.log2vol, float(std::max<uint64_t>(sub.budget, 1)), uint32_t(D), s.rho));
        if (shadow)
            shadow->checkBorderRadius(uint32_t(i), sub.log2vol, float(std::max<uint64_t>(sub.budget, 1)), s.rho, ext);
    }
    for (int d = 0; d < 8; ++d) {
        sp.coreLo[d] = sp.rootLo[d] = sub.lo[d];
        sp.coreHi[d] = sp.rootHi[d] = sub.hi[d];
        if (d < D && ext > 0.0f) {
            float e = ext / plan.cfg.scale[d];
            if (sub.lo[d] > 0.0f) sp.rootLo[d] = std::max(0.0f, sub.lo[d] - e);
            if (sub.hi[d] < 1.0f) sp.rootHi[d] = std::min(1.0f, sub.hi[d] + e);
        }
    }
    out.initial = samplesInBox(plan.s1.wave, sp.rootLo, sp.rootHi);
    int px0 = std::clamp(int(std::floor(sub.lo[0] * float(W))), 0, W - 1);
    int px1 = std::clamp(int(std::ceil(sub.hi[0] * float(W))), px0 + 1, W);
    int py0 = std::clamp(int(std::floor(sub.lo[1] * float(H))), 0, H - 1);
    int py1 = std::clamp(int(std::ceil(sub.hi[1] * float(H))), py0 + 1, H);
    sp.px0 = uint32_t(px0);
    sp.py0 = uint32_t(py0);
    sp.pw = uint32_t(px1 - px0);
    sp.ph = uint32_t(py1 - py0);
    sizeSubspace(out, plan, s, plan.darts);
    return out;
}

// K for SamplerSettings::darts 0 (kd_plan.h): the largest K up to autoDarts's
// that neither makes a subspace too large for --mem nor adds a wave to what
// K = 64 needs. Leaves the subspaces sized at it.
uint32_t chooseDarts(KdPlan& plan, const SamplerSettings& s, std::uint64_t maxBufferBytes) {
    const size_t nsub = plan.subspaces.size();
    std::vector<uint32_t> all(nsub);
    for (size_t i = 0; i < nsub; ++i) all[i] = uint32_t(i);
    plan.darts = kMinAutoDarts;
    const std::vector<std::vector<uint32_t>> waves = planWaves(plan, s, all, maxBufferBytes);
    const size_t baseWaves = waves.size();
    size_t fewest = nsub;
    for (const std::vector<uint32_t>& w : waves) fewest = std::min(fewest, w.size());
    for (uint32_t K = autoDarts(fewest); K > kMinAutoDarts; K /= 2u) {
        size_t largest = 0;
        for (PlannedSubspace& p : plan.subspaces) {
            sizeSubspace(p, plan, s, K);
            largest = std::max(largest, p.bytes);
        }
        plan.darts = K;
        if (largest <= plan.avail && planWaves(plan, s, all, maxBufferBytes).size() <= baseWaves) return K;
    }
    for (PlannedSubspace& p : plan.subspaces) sizeSubspace(p, plan, s, kMinAutoDarts);
    plan.darts = kMinAutoDarts;
    return kMinAutoDarts;
}

// What a plan at a --mem lacks: the bytes it would take, and what they are.
struct Shortfall {
    std::size_t need = 0;
    std::string parts;  // "(… of per-pixel accumulators, … for subspace i, the largest)"
};

// Stage 1 and the plan at s.memBytes; `shortfall` set (and the plan unfinished)
// when the budget cannot hold the accumulators, stage 1 and the largest subspace.
KdPlan planWithin(const Integrand& f, const SamplerSettings& s, const WaveBackend& backend, AccuracyShadow* shadow,
                  std::optional<Shortfall>& shortfall) {
    const std::uint64_t maxBufferBytes = backend.maxBufferBytes();
    KdPlan plan;
    plan.cfg = makeConfig(f.space(), s);
    auto t0 = Clock::now();
    plan.s1 = runStage1(f, s, plan.cfg);
    plan.stage1Seconds = since(t0);
    if (s.validate) validateWave(plan.s1.wave, "stage 1", true);
    if (shadow) shadow->checkStage1(plan.s1.wave);

    auto t1 = Clock::now();
    const size_t nsub = plan.s1.subspaces.size();
    const size_t pixels = size_t(s.width) * size_t(s.height);
    plan.accBytes = pixels * (KD_ACC_N * sizeof(double) + sizeof(uint32_t));
    plan.fixedBytes = plan.s1.wave.bytes() + plan.accBytes;
    plan.avail = s.memBytes > plan.fixedBytes ? s.memBytes - plan.fixedBytes : 0;
    plan.darts = s.darts > 0 ? uint32_t(s.darts) : kMinAutoDarts;
    plan.subspaces.reserve(nsub);
    for (size_t i = 0; i < nsub; ++i) plan.subspaces.push_back(planSubspace(plan, s, i, shadow));
    if (s.darts == 0 && s.dartTries == 1 && nsub > 0) chooseDarts(plan, s, maxBufferBytes);
    const uint32_t K = plan.darts;
    plan.cfg.params.ip.w = K;
    // A wave holds at least one subspace: a budget below the accumulators,
    // stage 1's samples and the largest subspace cannot be kept, and is
    // refused rather than exceeded silently.
    size_t largestPlan = 0, largestAt = 0;
    for (size_t i = 0; i < nsub; ++i)
        if (plan.subspaces[i].bytes > largestPlan) largestPlan = plan.subspaces[i].bytes, largestAt = i;
    if (nsub > 0 && largestPlan > plan.avail) {
        shortfall = Shortfall{plan.fixedBytes + largestPlan,
                              "(" + formatBytes(double(plan.accBytes)) + " of pixel accumulators, " +
                                  formatBytes(double(plan.s1.wave.bytes())) + " of stage-1 samples, " +
                                  formatBytes(double(largestPlan)) + " for subspace " + std::to_string(largestAt) +
                                  ", the largest)"};
        return plan;
    }
    for (size_t i = 0; i < nsub; ++i) {
        const std::size_t need = kd::largestBufferBytes(kd::countsOf(plan.subspaces[i].spec), K);
        if (need > maxBufferBytes)
            throw Error("kd-tree sampler: subspace " + std::to_string(i) + " needs a buffer of " + std::to_string(need) +
                        " bytes, more than the " + std::to_string(maxBufferBytes) +
                        " bytes one buffer of device " + backend.name() + " may hold: use smaller subspaces (a smaller --u0, a larger "
                        "--omega) or fewer spp");
    }
    plan.planSeconds = since(t1);
    return plan;
}

}  // namespace

KdPlan planKdRender(const Integrand& f, const SamplerSettings& s, const WaveBackend& backend, AccuracyShadow* shadow) {
    std::optional<Shortfall> shortfall;
    KdPlan plan = planWithin(f, s, backend, shadow, shortfall);
    if (!shortfall) return plan;
    // The bytes this plan lacks are not the least --mem that works: stage 1's
    // samples grow with the budget (Eq. 1), and more of them cut the space into
    // more, smaller subspaces, so a plan at a larger budget can need less (the
    // default scene at 320x240: 28.2 MiB at a --mem of 64 KiB, where about
    // 8.5 MB works). Planned again (stage 1 is 1–5 % of the render) at the
    // figure, then 25 % more at a time, until a budget fits.
    // Then halved toward the given budget a few times (each budget named is
    // one that was planned and fits, whether or not a smaller one would).
    SamplerSettings trial = s;
    auto fits = [&](std::size_t mem, std::size_t* need) {
        trial.memBytes = mem;
        std::optional<Shortfall> again;
        planWithin(f, trial, backend, nullptr, again);
        if (again && need) *need = again->need;
        return !again;
    };
    std::size_t enough = 0, candidate = shortfall->need, tooSmall = s.memBytes;
    constexpr std::size_t kMaxMem = std::size_t(1) << 40;  // --mem's range
    for (int attempt = 0; s.findEnoughMem && attempt < 6 && !enough && candidate <= kMaxMem; ++attempt) {
        std::size_t need = 0;
        if (fits(candidate, &need)) enough = candidate;
        else tooSmall = candidate, candidate = std::max(need, candidate + candidate / 4);
    }
    for (int step = 0; step < 6 && enough && enough - tooSmall > enough / 64; ++step) {
        const std::size_t mid = tooSmall + (enough - tooSmall) / 2;
        (fits(mid, nullptr) ? enough : tooSmall) = mid;
    }
    const std::string given = formatBytes(double(s.memBytes));
    const std::string need = formatBytes(double(shortfall->need)) == given ? formatBytesExact(shortfall->need)
                                                                           : formatBytes(double(shortfall->need));
    // Kept under the 400 characters a terminal message is cut at (kdar/error.h).
    throw MemoryBudgetError(
        "kd-tree sampler: --mem " + given + " is too small for this render" +
        (enough ? "; --mem " + std::to_string(enough) + " (" + formatBytes(double(enough)) + ") is enough (planned at it)"
                : std::string()) +
        ". At " + given + " the plan needs " + need + " " + shortfall->parts + ". Or: " +
        (plan.fixedBytes < s.memBytes ? std::string("a smaller --u0 (smaller subspaces), ") : std::string()) +
        (s.spp == 1 && directStage2AtTwoSpp(s) ? std::string("--spp 2 (stage-2 samples not stored)")
                                               : std::string("fewer spp or pixels")));
}

uint32_t autoDarts(std::size_t treesPerWave) {
    uint32_t K = kMinAutoDarts;
    while (K < kMaxDarts && std::size_t(K) * std::max<std::size_t>(treesPerWave, 1) < kDartsPerDispatch) K *= 2u;
    return K;
}

std::vector<std::vector<uint32_t>> planWaves(const KdPlan& plan, const SamplerSettings& s,
                                              const std::vector<uint32_t>& ids, std::uint64_t maxBufferBytes) {
    const uint32_t K = plan.darts;
    std::vector<std::vector<uint32_t>> waves;
    std::vector<uint32_t> current;
    size_t bytes = 0;
    kd::WaveCounts counts;
    for (uint32_t id : ids) {
        const PlannedSubspace& p = plan.subspaces[id];
        const kd::WaveCounts one = kd::countsOf(p.spec);
        const bool full = !current.empty() &&
                          (bytes + p.bytes > plan.avail ||
                           (s.waveSubspaces > 0 && current.size() >= size_t(s.waveSubspaces)) ||
                           kd::largestBufferBytes(counts + one, K) > maxBufferBytes);
        if (full) {
            waves.push_back(std::move(current));
            current.clear();
            bytes = 0;
            counts = kd::WaveCounts{};
        }
        current.push_back(id);
        bytes += p.bytes;
        counts = counts + one;
    }
    if (!current.empty()) waves.push_back(std::move(current));
    return waves;
}

}  // namespace kdar::sampler
