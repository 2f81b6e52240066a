// stage1.cpp — see stage1.h. Invocation mapping: stage 1 is one tree on the
// host, run by the same kernel loops as stage 2 with K = 1 (DESIGN.md §3 stage 1.2:
// one dart per step into the largest-error leaf; the kernels' heap orders leaves
// by error with ties broken by lower node index). Deterministic: one tree, fixed order.
#include "sampler/stage1.h"

#include <algorithm>
#include <cmath>

#include "cpu_reference/kdtree/kd_wave.h"
#include "cpu_reference/parallel.h"

namespace kdar::sampler {

kd::EvalFn makeEval(const Integrand& f) {
    return [&f](const float* pts, std::size_t count, float* out, bool motion) {
        thread_local std::vector<SampleValue> v;  // one per worker: no allocation per round
        v.resize(count);
        if (motion) f.evaluate(pts, count, v.data());
        else f.evaluateRadiance(pts, count, v.data());
        for (std::size_t i = 0; i < count; ++i) {
            float* o = out + i * 8;
            o[0] = v[i].rgb[0];
            o[1] = v[i].rgb[1];
            o[2] = v[i].rgb[2];
            o[3] = v[i].depth;
            o[4] = v[i].velocity[0];
            o[5] = v[i].velocity[1];
            o[6] = 0.0f;
            o[7] = 0.0f;
        }
    };
}

// The error metric's level (docs/sampler.md, "Error metric"): the median |Y| of
// the seeds, or their mean |Y| when most are 0, as a power of two 2^e; the metric
// multiplies Y by 2^-e. Scaling all radiance by 2^k moves e by k exactly, so the
// metric, and every sample position, stays bit-identical.
float levelScaleOf(const kd::Wave& w) {
    std::vector<float> y;
    double sum = 0.0;
    for (uint32_t s = 0; s < w.field(0, KT_SAMPLE_COUNT); ++s) {
        if (w.sflag[s] & KD_S_NONFINITE) continue;
        y.push_back(std::abs(w.sval[size_t(s) * 4 + 3]));
        sum += y.back();
    }
    if (y.empty()) return 1.0f;
    std::nth_element(y.begin(), y.begin() + y.size() / 2, y.end());
    double level = y[y.size() / 2];
    if (!(level > 0.0)) level = sum / double(y.size());
    if (!(level > 0.0) || !std::isfinite(level)) return 1.0f;
    int e = 0;
    std::frexp(level, &e);  // level = m · 2^e, m in [0.5, 1)
    return float(std::ldexp(1.0, std::clamp(1 - e, -120, 120)));
}

Stage1 runStage1(const Integrand& f, const SamplerSettings& s, const KdConfig& cfg) {
    Stage1 r;
    const int D = cfg.D;
    const uint64_t NT = uint64_t(s.width) * uint64_t(s.height) * uint64_t(s.spp);
    const uint32_t perSampleNodes = kd::nodeCapacity(1024, uint32_t(s.u2));
    const std::size_t bps = kd::treeBytes(1024, perSampleNodes, 0, 0, s.dartTries > 1) / 1024;
    r.sizing = initialSizing(NT, D, s.omega, s.memBytes, s.u0, bps);
    const uint64_t NI = r.sizing.NI;
    r.seeds = std::max<uint64_t>(1, (NI + 1) / 2);

    kd::TreeSpec spec;
    spec.subspace = 0xFFFFFFFFu;
    spec.budget = uint32_t(NI - r.seeds);
    spec.sampleCap = uint32_t(NI) + 1;
    spec.nodeCap = kd::nodeCapacity(spec.sampleCap, uint32_t(s.u0));
    for (int d = 0; d < 8; ++d) {
        spec.rootLo[d] = spec.coreLo[d] = 0.0f;
        spec.rootHi[d] = spec.coreHi[d] = 1.0f;
    }
    spec.pw = spec.ph = 0;
    r.wave.allocate(cfg.stage1, {spec});

    // Seeding: one batch.
    std::vector<float> pts(size_t(r.seeds) * D);
    for (uint64_t i = 0; i < r.seeds; ++i)
        for (int d = 0; d < D; ++d)
            pts[i * D + d] = kd::rngFloat(s.seed, 0u, uint32_t(i), RNG_SEEDING + uint32_t(d));
    std::vector<float> out(size_t(r.seeds) * 8);
    kd::EvalFn eval = makeEval(f);
    // The seeds are independent points: evaluated on every worker (each value
    // depends on its point alone, so the chunking changes no bit).
    parallelFor(r.seeds, [&](size_t b, size_t e) { eval(&pts[b * D], e - b, &out[b * 8], true); }, 64);
    kd::Kernels k = r.wave.kernels();
    for (uint64_t i = 0; i < r.seeds; ++i) {
        uint32_t si = r.wave.addSample(0, &pts[i * D], KD_S_OWN | KD_S_EVAL);
        const float* o = &out[i * 8];
        k.kdWriteValue(si, o[0], o[1], o[2], o[3], o[4], o[5]);
    }
    r.levelScale = levelScaleOf(r.wave);
    r.wave.params.fp.w = r.levelScale;
    kd::buildAll(r.wave);
    r.rounds = kd::runRounds(r.wave, eval);

    // Subspaces: the leaves, in node order.
    const kd::Wave& w = r.wave;
    const uint32_t nodes = w.field(0, KT_NODE_COUNT);
    std::vector<double> err, vol;
    std::vector<uint64_t> n;
    float lmax = -3.0e38f, vmax = -3.0e38f;
    for (uint32_t i = 0; i < nodes; ++i)
        if (w.nlink[i * 4] == KD_NONE) {
            lmax = std::max(lmax, w.nstat[i * 4]);
            vmax = std::max(vmax, w.nstat[i * 4 + 2]);
        }
    for (uint32_t i = 0; i < nodes; ++i) {
        if (w.nlink[i * 4] != KD_NONE) continue;
        Subspace sub;
        sub.node = i;
        for (int d = 0; d < 8; ++d) {
            sub.lo[d] = w.nlo[size_t(i) * KD_MAXD + d];
            sub.hi[d] = w.nhi[size_t(i) * KD_MAXD + d];
        }
        sub.n = w.nlink[i * 4 + 2];
        sub.log2err = w.nstat[i * 4];
        sub.log2vol = w.nstat[i * 4 + 2];
        err.push_back(std::exp2(double(sub.log2err) - double(lmax)));
        vol.push_back(std::exp2(double(sub.log2vol) - double(vmax)));
        n.push_back(sub.n);
        r.subspaces.push_back(sub);
    }
    // The defensive mixture of the generations (generation.h) at the subspace
    // level too: a share `adaptivity` of the budget follows the error, the rest
    // the volume, so no subspace's pixels fall far below the mean spp.
    double se = 0.0, sv = 0.0;
    for (size_t i = 0; i < err.size(); ++i) {
        if (std::isfinite(err[i])) se += err[i];
        sv += vol[i];
    }
    std::vector<double> mix(err.size());
    for (size_t i = 0; i < err.size(); ++i)
        mix[i] = (se > 0.0 ? double(s.adaptivity) * (std::isfinite(err[i]) ? err[i] : 0.0) / se : 0.0) +
                 (sv > 0.0 ? (1.0 - double(s.adaptivity)) * vol[i] / sv : 0.0);
    std::vector<uint64_t> B = computeBudgets(mix, vol, n, NT);
    // Every generation gives each stratum (each pixel a subspace covers, at least)
    // a dart (generation.h): two generations' worth of darts per covered pixel,
    // or what spp allows, before the error decides the rest.
    std::vector<uint64_t> minimum;
    for (const Subspace& sub : r.subspaces) {
        const double px = std::ceil(double(sub.hi[0]) * s.width) - std::floor(double(sub.lo[0]) * s.width);
        const double py = std::ceil(double(sub.hi[1]) * s.height) - std::floor(double(sub.lo[1]) * s.height);
        minimum.push_back(uint64_t(std::max(0.0, px * py)) * uint64_t(std::min(s.spp, 2)));
    }
    B = applyMinimum(B, minimum);
    for (size_t i = 0; i < B.size(); ++i) r.subspaces[i].budget = B[i];
    return r;
}

std::vector<uint32_t> samplesInBox(const kd::Wave& w, const float* lo, const float* hi) {
    const uint32_t D = w.params.ip.x;
    std::vector<uint32_t> out, stack{0u};
    while (!stack.empty()) {
        uint32_t n = stack.back();
        stack.pop_back();
        bool overlap = true;
        for (uint32_t d = 0; d < D; ++d)
            overlap = overlap && w.nlo[size_t(n) * KD_MAXD + d] < hi[d] && lo[d] < w.nhi[size_t(n) * KD_MAXD + d];
        if (!overlap) continue;
        if (w.nlink[n * 4] != KD_NONE) {
            stack.push_back(w.nlink[n * 4]);
            stack.push_back(w.nlink[n * 4] + 1);
            continue;
        }
        for (uint32_t s = w.nlink[n * 4 + 1]; s != KD_NONE; s = w.snext[s]) {
            bool in = true;
            for (uint32_t d = 0; d < D; ++d) {
                float c = w.spos[size_t(s) * KD_MAXD + d];
                in = in && c >= lo[d] && c < hi[d];
            }
            if (in) out.push_back(s);
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

uint32_t locateLeaf(const kd::Wave& w, const float* p) {
    const uint32_t D = w.params.ip.x;
    uint32_t n = 0;
    while (w.nlink[n * 4] != KD_NONE) {
        uint32_t c0 = w.nlink[n * 4];
        bool left = true;
        for (uint32_t d = 0; d < D; ++d)
            if (p[d] >= w.nhi[size_t(c0) * KD_MAXD + d]) left = false;
        n = left ? c0 : c0 + 1;
    }
    return n;
}

}  // namespace kdar::sampler
