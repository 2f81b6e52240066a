// kdtree_sampler.cpp — renderKdTree: the kd-tree parallel adaptive sampler of
// Liu, Wu & Zheng 2012 on the CPU reference path (paper §4–§6; DESIGN.md §3).
//
// Stage 1 (stage1.cpp) → subspaces and budgets; stage 2 in waves sized from
// memBytes (each wave: gather stage-1 samples of the extended boxes, build,
// rounds of K darts per subspace, each tree's rounds run to completion in one CPU
// task, bit-identical to lock-step rounds, see kd_rounds.cpp); then per
// wave: noise removal, final split + splat into int64 sub-images, and a gather
// of the sub-images into double accumulators in subspace order. Every subspace's
// work depends only on its own inputs and the gather order is the subspace
// order, so the image is bitwise the same for any thread count and wave size.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

#include "cpu_reference/kdtree/kd_wave.h"
#include "cpu_reference/parallel.h"
#include "kdar/bytes.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "kdar/wave_backend.h"
#include "sampler/accuracy_shadow.h"
#include "sampler/kd_config.h"
#include "sampler/stage1.h"
#include "sampler/validate_tree.h"

namespace kdar {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Planned {
    kd::TreeSpec spec;
    std::vector<uint32_t> initial;  // stage-1 sample indices in the extended box
    std::size_t bytes = 0;
};

// FNV-1a over 32-bit words (a word per step: the hashes run over every sample).
uint64_t fnv(uint64_t h, uint32_t v) { return (h ^ v) * 1099511628211ull; }
uint32_t bitsOf(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

}  // namespace

// The CPU path's progress: the fraction of NT evaluated so far, reported from the
// evaluating worker (the callback is thread-safe and monotone per call site by
// contract; the count is atomic, so each report is at least the previous one).
class ProgressIntegrand final : public Integrand {
public:
    ProgressIntegrand(const Integrand& f, const SamplerSettings& s)
        : f_(f), report_(s.progress), total_(double(s.width) * double(s.height) * double(s.spp)) {}
    const RenderSpace& space() const override { return f_.space(); }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        f_.evaluate(p, n, out);
        const uint64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
        if (done - std::min(done, reported_.load(std::memory_order_relaxed)) >= uint64_t(total_ / 200.0) + 1) {
            reported_.store(done, std::memory_order_relaxed);
            report_(std::min(1.0, double(done) / total_));
        }
    }

private:
    const Integrand& f_;
    const std::function<void(double)>& report_;
    double total_;
    mutable std::atomic<uint64_t> done_{0}, reported_{0};
};

RenderResult renderKdTree(const Integrand& f, const SamplerSettings& s) {
    if (!s.progress) {
        CpuWaveBackend cpu(f);
        return renderKdTree(f, s, cpu);
    }
    ProgressIntegrand counted(f, s);
    CpuWaveBackend cpu(counted);
    return renderKdTree(counted, s, cpu);
}

RenderResult renderKdTree(const Integrand& f, const SamplerSettings& s, WaveBackend& backend) {
    const RenderSpace& space = f.space();
    const sampler::KdConfig cfg = sampler::makeConfig(space, s);
    if (s.waveSubspaces < 0) throw Error("kd-tree sampler: waveSubspaces must be >= 0");
    if (s.accuracyShadow && !backend.runsCpuReference())
        throw Error("kd-tree sampler: the accuracy shadow watches the CPU reference's loops; backend " +
                    backend.name() + " runs them elsewhere (render on the CPU: --device cpu)");
    WorkerLimit limit(s.threads);
    backend.setSyncEveryStage(s.validate);  // the validator reads the host copy
    const int D = cfg.D, W = s.width, H = s.height;
    const uint32_t K = uint32_t(s.darts);
    RenderResult result;
    RenderStats& st = result.stats;
    // The accuracy shadow (accuracy_shadow.h): reads the buffers after each stage
    // and around each generation pass; changes nothing.
    std::unique_ptr<sampler::AccuracyShadow> shadow;
    if (s.accuracyShadow) {
        shadow = std::make_unique<sampler::AccuracyShadow>(W, H, uint32_t(D), s.reconstruction == Reconstruction::Cells);
        shadow->checkSetup();
    }

    // ---- stage 1
    auto t0 = Clock::now();
    sampler::Stage1 s1 = sampler::runStage1(f, s, cfg);
    if (s.validate) sampler::validateWave(s1.wave, "stage 1", true);
    if (shadow) shadow->checkStage1(s1.wave);
    st.addStage("stage1", since(t0));
    const uint64_t NT = s1.sizing.NT;
    const size_t nsub = s1.subspaces.size();

    // ---- plan: extended boxes, initial samples, capacities, waves
    auto t1 = Clock::now();
    std::vector<Planned> plan(nsub);
    for (size_t i = 0; i < nsub; ++i) {
        const sampler::Subspace& sub = s1.subspaces[i];
        kd::TreeSpec& sp = plan[i].spec;
        sp.subspace = uint32_t(i);
        sp.budget = uint32_t(sub.budget);
        float ext = 0.0f;
        if (s.borderExtension) {
            ext = kd::kdExp2(kd::kdLog2Radius(sub.log2vol, float(std::max<uint64_t>(sub.budget, 1)),
                                              uint32_t(D), s.rho));
            if (shadow)
                shadow->checkBorderRadius(uint32_t(i), sub.log2vol, float(std::max<uint64_t>(sub.budget, 1)), s.rho,
                                          ext);
        }
        for (int d = 0; d < 8; ++d) {
            sp.coreLo[d] = sp.rootLo[d] = sub.lo[d];
            sp.coreHi[d] = sp.rootHi[d] = sub.hi[d];
            if (d < D && ext > 0.0f) {
                float e = ext / cfg.scale[d];
                if (sub.lo[d] > 0.0f) sp.rootLo[d] = std::max(0.0f, sub.lo[d] - e);
                if (sub.hi[d] < 1.0f) sp.rootHi[d] = std::min(1.0f, sub.hi[d] + e);
            }
        }
        plan[i].initial = sampler::samplesInBox(s1.wave, sp.rootLo, sp.rootHi);
        sp.sampleCap = uint32_t(plan[i].initial.size()) + sp.budget + K;
        // Splits by count, plus the cuts at pixel boundaries of the extended box (kdPixelSplit).
        const auto pixelsSpanned = [](float lo, float hi, int res) {
            return std::size_t(std::ceil(hi * float(res)) - std::floor(lo * float(res)));
        };
        const std::size_t cuts = pixelsSpanned(sp.rootLo[0], sp.rootHi[0], W) * pixelsSpanned(sp.rootLo[1], sp.rootHi[1], H);
        sp.nodeCap = uint32_t(kd::nodeCapacity(sp.sampleCap, uint32_t(s.u2)) + 2 * cuts);
        int px0 = std::clamp(int(std::floor(sub.lo[0] * float(W))), 0, W - 1);
        int px1 = std::clamp(int(std::ceil(sub.hi[0] * float(W))), px0 + 1, W);
        int py0 = std::clamp(int(std::floor(sub.lo[1] * float(H))), 0, H - 1);
        int py1 = std::clamp(int(std::ceil(sub.hi[1] * float(H))), py0 + 1, H);
        sp.px0 = uint32_t(px0);
        sp.py0 = uint32_t(py0);
        sp.pw = uint32_t(px1 - px0);
        sp.ph = uint32_t(py1 - py0);
        // The tree's arrays, and its share of the round scratch (K points and values
        // of the evaluation batch) that the peak counts too.
        plan[i].bytes = kd::treeBytes(sp.sampleCap, sp.nodeCap, K, size_t(sp.pw) * sp.ph, s.dartTries > 1) +
                        size_t(K) * (D + 8) * sizeof(float);
    }
    const size_t pixels = size_t(W) * H;
    const size_t accBytes = pixels * (KD_ACC_N * sizeof(double) + sizeof(uint32_t));
    const size_t fixedBytes = s1.wave.bytes() + accBytes;
    const size_t avail = s.memBytes > fixedBytes ? s.memBytes - fixedBytes : 0;
    // A wave holds at least one subspace: a budget below the accumulators,
    // stage 1's samples and the largest subspace cannot be kept, and is
    // refused rather than exceeded silently.
    size_t largestPlan = 0, largestAt = 0;
    for (size_t i = 0; i < nsub; ++i)
        if (plan[i].bytes > largestPlan) largestPlan = plan[i].bytes, largestAt = i;
    if (nsub > 0 && largestPlan > avail)
        throw MemoryBudgetError("kd-tree sampler: --mem " + formatBytes(double(s.memBytes)) + " is too small for this render: it needs at least " +
                    formatBytes(double(fixedBytes + largestPlan)) + " (" + formatBytes(double(accBytes)) +
                    " of per-pixel accumulators, " + formatBytes(double(s1.wave.bytes())) + " of stage-1 samples and " +
                    formatBytes(double(largestPlan)) + " for subspace " + std::to_string(largestAt) +
                    ", the largest); give a larger --mem, or fewer spp or pixels");
    // Waves: consecutive subspaces while the wave fits memBytes, the subspace cap,
    // and the backend's largest buffer (no array of a wave may exceed it).
    const uint64_t bufLimit = backend.maxBufferBytes();
    auto largest = [&](const kd::WaveCounts& c) { return kd::largestBufferBytes(c, K); };
    std::vector<std::pair<size_t, size_t>> waves;  // [begin, end) of subspace ids
    {
        size_t b = 0, bytes = 0;
        kd::WaveCounts counts;
        for (size_t i = 0; i < nsub; ++i) {
            const kd::WaveCounts one = kd::countsOf(plan[i].spec);
            if (largest(one) > bufLimit)
                throw Error("kd-tree sampler: subspace " + std::to_string(i) + " needs a buffer of " +
                            std::to_string(largest(one)) + " bytes, more than the " + std::to_string(bufLimit) +
                            " bytes one buffer of device " + backend.name() +
                            " may hold: use smaller subspaces (a smaller --u0, a larger --omega) or fewer spp");
            bool full = (i > b) && (bytes + plan[i].bytes > avail ||
                                    (s.waveSubspaces > 0 && i - b >= size_t(s.waveSubspaces)) ||
                                    largest(counts + one) > bufLimit);
            if (full) {
                waves.emplace_back(b, i);
                b = i;
                bytes = 0;
                counts = kd::WaveCounts{};
            }
            bytes += plan[i].bytes;
            counts = counts + one;
        }
        if (nsub > b) waves.emplace_back(b, nsub);
    }
    st.addStage("stage2", since(t1));

    // ---- waves
    std::vector<double> acc(pixels * KD_ACC_N, 0.0);  // the accumulators of splat.h, summed over subspaces
    std::vector<uint32_t> sppAcc(pixels, 0);
    std::size_t peak = fixedBytes;
    std::size_t heldAtPeak = s1.wave.sflag.size();
    uint64_t darts = 0, rounds = 0, stalled = 0, rejected = 0, outliers = 0, nonfinite = 0, generations = 0, holes = 0,
             dropped = 0, own = 0;
    uint64_t hash = 1469598103934665603ull, positionHash = 1469598103934665603ull;
    kd::Wave w;  // one set of buffers for every wave: the later ones reuse the memory
    w.observer = shadow.get();  // the CPU loops call it around each generation pass
    uint32_t waveIndex = 0;
    for (const auto& [wb, we] : waves) {
        auto t2 = Clock::now();
        std::vector<kd::TreeSpec> specs;
        for (size_t i = wb; i < we; ++i) specs.push_back(plan[i].spec);
        kd::KdParams params = cfg.params;
        params.fp.w = s1.levelScale;
        w.allocate(params, specs);
        if (shadow) shadow->beginWave(waveIndex++, w);
        const std::size_t waveBytes = fixedBytes + w.bytes() + size_t(w.treeCount()) * K * (D + 8) * sizeof(float);
        if (waveBytes > peak) {
            peak = waveBytes;
            // The samples the sampler holds at that peak: the wave's slots and stage 1's.
            heldAtPeak = w.sflag.size() + s1.wave.sflag.size();
        }
        for (uint32_t t = 0; t < w.treeCount(); ++t) {
            const kd::TreeSpec& sp = w.specs[t];
            for (uint32_t src : plan[wb + t].initial) {
                const float* p = &s1.wave.spos[size_t(src) * KD_MAXD];
                bool in = true;
                for (int d = 0; d < D; ++d) in = in && p[d] >= sp.coreLo[d] && p[d] < sp.coreHi[d];
                uint32_t fl = KD_S_EVAL | (in ? KD_S_OWN : 0u) | (s1.wave.sflag[src] & KD_S_NONFINITE);
                uint32_t dst = w.addSample(t, p, fl);
                for (int c = 0; c < 4; ++c) {
                    w.sval[size_t(dst) * 4 + c] = s1.wave.sval[size_t(src) * 4 + c];
                    w.saux[size_t(dst) * 4 + c] = s1.wave.saux[size_t(src) * 4 + c];
                }
            }
        }
        backend.build(w);
        if (s.validate) sampler::validateWave(w, "stage 2 build", false);
        kd::RoundStats rs = backend.rounds(w);
        if (s.validate) sampler::validateWave(w, "stage 2 rounds", false);
        if (shadow) {
            shadow->checkFinishedGenerations(w);  // each tree's last generation (no pass follows it)
            shadow->checkTreeVolumes(w);
        }
        st.addStage("stage2", since(t2));
        rounds += rs.rounds;
        darts += rs.darts;
        stalled += rs.stalled;

        auto t3 = Clock::now();
        backend.noise(w);
        if (s.validate) sampler::validateWave(w, "stage 2 noise", false);
        st.addStage("reconstruct", since(t3));

        auto t4 = Clock::now();
        backend.splat(w);
        if (s.validate) sampler::validateWave(w, "stage 2 splat", false);
        if (shadow) shadow->checkSplat(w);
        parallelFor(size_t(H), [&](size_t yb, size_t ye) {
            for (size_t y = yb; y < ye; ++y)
                for (uint32_t t = 0; t < w.treeCount(); ++t) {
                    const uint32_t py0 = w.field(t, KT_PY0), ph = w.field(t, KT_PH);
                    if (y < py0 || y >= py0 + ph) continue;
                    const uint32_t px0 = w.field(t, KT_PX0), pw = w.field(t, KT_PW);
                    for (uint32_t x = px0; x < px0 + pw; ++x) {
                        const size_t o = w.field(t, KT_IMG_BASE) + (y - py0) * pw + (x - px0);
                        const size_t p = y * size_t(W) + x;
                        const uint32_t* rec = &w.simg[o * KD_IMG_WORDS];
                        for (uint32_t i = 0; i < KD_ACC_N; ++i) {
                            float m;
                            std::memcpy(&m, &rec[2 * i], 4);
                            acc[p * KD_ACC_N + i] += std::ldexp(double(m), int32_t(rec[2 * i + 1]));
                        }
                        sppAcc[p] += w.sspp[o];
                    }
                }
        }, 1);
        for (size_t o = 0; o < w.sspp.size(); ++o) dropped += w.simg[o * KD_IMG_WORDS + KD_IMG_DROPPED];
        st.addStage("splat", since(t4));
        if (s.progress) s.progress(double(we) / double(nsub));  // a device path reports per wave

        for (uint32_t t = 0; t < w.treeCount(); ++t) {
            rejected += w.field(t, KT_REJECTED);
            outliers += w.field(t, KT_OUTLIERS);
            nonfinite += w.field(t, KT_NONFINITE);
            dropped += w.field(t, KT_DROPPED);
            generations = std::max<uint64_t>(generations, w.field(t, KT_GEN));
            holes += w.field(t, KT_HOLES);
            hash = fnv(hash, w.specs[t].subspace);
            const uint32_t sb = w.field(t, KT_SAMPLE_BASE), se = sb + w.field(t, KT_SAMPLE_COUNT);
            for (uint32_t i = sb; i < se; ++i) {
                if ((w.sflag[i] & (KD_S_OWN | KD_S_EVAL)) == (KD_S_OWN | KD_S_EVAL)) own++;
                hash = fnv(hash, w.sflag[i]);
                positionHash = fnv(positionHash, w.sflag[i] & ~uint32_t(KD_S_NONFINITE));
                for (int d = 0; d < D; ++d) {
                    hash = fnv(hash, bitsOf(w.spos[size_t(i) * KD_MAXD + d]));
                    positionHash = fnv(positionHash, bitsOf(w.spos[size_t(i) * KD_MAXD + d]));
                }
                for (int c = 0; c < 4; ++c) hash = fnv(hash, bitsOf(w.sval[size_t(i) * 4 + c]));
            }
        }
    }

    // ---- image
    auto t5 = Clock::now();
    result.image = Image(W, H);
    std::vector<float>& sppAov = result.image.aov("spp");
    std::vector<float>& weightAov = result.image.aov("weight");
    std::vector<float>& subAov = result.image.aov("subspace");
    std::vector<float>& errAov = result.image.aov("error");
    std::vector<uint32_t> subOfNode(s1.wave.field(0, KT_NODE_COUNT), 0);
    for (size_t i = 0; i < nsub; ++i) subOfNode[s1.subspaces[i].node] = uint32_t(i);
    std::vector<uint32_t> fallbackCount(size_t(H), 0);  // per row: pixels that no sample landed in
    parallelFor(size_t(H), [&](size_t yb, size_t ye) {
        for (size_t y = yb; y < ye; ++y)
            for (int x = 0; x < W; ++x) {
                const size_t p = y * size_t(W) + size_t(x);
                const double* a = &acc[p * KD_ACC_N];
                // The estimator where a sample landed in the pixel, else the leaf means
                // of the cells that cover it (docs/sampler.md, "Reconstruction").
                const double den = a[KD_ACC_DEN], cover = a[KD_ACC_COVER];
                if (!(den > 0.0)) fallbackCount[y]++;
                for (int c = 0; c < 3; ++c)
                    result.image.rgb[p * 3 + c] = den > 0.0     ? float(a[KD_ACC_NUM + c] / den)
                                                  : cover > 0.0 ? float(a[KD_ACC_FB + c] / cover)
                                                                : 0.0f;
                weightAov[p] = float(cover);
                errAov[p] = cover > 0.0 ? float(a[KD_ACC_ERR] / cover) : 0.0f;
                sppAov[p] = float(sppAcc[p]);
                float c[8] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
                c[0] = (float(x) + 0.5f) / float(W);
                c[1] = (float(y) + 0.5f) / float(H);
                subAov[p] = float(subOfNode[sampler::locateLeaf(s1.wave, c)]);
            }
    }, 1);
    result.image.flushDenormals();
    st.addStage("splat", since(t5));
    if (shadow) {
        shadow->checkImage(result.image);
        st.accuracy = shadow->report();
        st.set("accuracy_over_bound", double(st.accuracy.overBound()));
    }

    uint64_t fallbackPixels = 0;
    for (uint32_t c : fallbackCount) fallbackPixels += c;
    std::vector<uint64_t> budgets;
    for (const auto& sub : s1.subspaces) budgets.push_back(sub.budget);
    std::sort(budgets.begin(), budgets.end());
    st.set("D", D);
    st.set("NT", double(NT));
    st.set("NI", double(s1.sizing.NI));
    st.set("NDelta", double(nsub));
    st.set("NDelta_eq1", double(s1.sizing.NDelta));
    st.set("image_scale", cfg.imageScale);
    st.set("budget_min", budgets.empty() ? 0.0 : double(budgets.front()));
    st.set("budget_median", budgets.empty() ? 0.0 : double(budgets[budgets.size() / 2]));
    st.set("budget_max", budgets.empty() ? 0.0 : double(budgets.back()));
    st.set("samples", double(own));
    st.set("darts", double(darts));
    st.set("rejected", double(rejected + s1.wave.field(0, KT_REJECTED)));
    st.set("outliers", double(outliers));
    st.set("nonfinite", double(nonfinite));
    st.set("dropped", double(dropped));
    st.set("stalled", double(stalled));
    st.set("rounds", double(rounds));
    st.set("generations", double(generations));
    st.set("strata_without_darts", double(holes));
    st.set("fallback_pixels", double(fallbackPixels));
    st.set("waves", double(waves.size()));
    st.set("sample_hash", double(hash >> 12));
    st.set("position_hash", double(positionHash >> 12));  // positions and flags only: the radiance scale test
    st.peakBytes = peak;
    st.set("bytes_per_sample", double(peak) / double(NT));
    // The sampler's state at its peak over the samples it holds then (waves cap the
    // peak, so peak/NT hides the per-sample cost when there are several).
    st.set("sampler_bytes_per_sample", double(peak) / double(std::max<std::size_t>(heldAtPeak, 1)));
    return result;
}

}  // namespace kdar
