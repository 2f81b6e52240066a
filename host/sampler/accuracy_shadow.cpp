// accuracy_shadow.cpp — see accuracy_shadow.h; the oracle's formulas and bounds
// are in accuracy_oracle.h, their derivations in docs/limits.md.
#include "sampler/accuracy_shadow.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "cpu_reference/parallel.h"
#include "sampler/accuracy_oracle.h"

namespace kdar::sampler {

namespace {

using oracle::kU;
constexpr double kFlush = 0x1p-99;   // below the kernels' 2^-100 volume flushes: compared absolutely
constexpr double kRadiusTiny = 0x1p-124;  // kdExp2 flushes below 2^-125
constexpr float kFltMin = 1.17549435e-38f;

// The float path's Kernels, only read here (their members are the buffers).
kd::Kernels kernelsOf(const kd::Wave& w) { return const_cast<kd::Wave&>(w).kernels(); }

uint32_t genOf(const kd::Wave& w, uint32_t s) { return (w.sflag[s] & KD_S_GEN_MASK) >> KD_S_GEN_SHIFT; }
bool isLeaf(const kd::Wave& w, uint32_t n) { return w.nlink[size_t(n) * 4] == KD_NONE; }

// A compensated (Neumaier) sum: exact enough to stand for the exact sum of the
// float products it is given (each exact in double).
struct ExactSum {
    double sum = 0.0, comp = 0.0, abs = 0.0;
    uint32_t n = 0;
    void add1(double x) {
        const double t = sum + x;
        comp += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
        sum = t;
    }
    // The accumulator's term x·y (kdAccAdd): zeros and denormal inputs add nothing.
    void term(float x, float y) {
        if (x == 0.0f || !(y > 0.0f) || std::abs(x) < kFltMin || y < kFltMin) return;
        const double p = double(x) * double(y);
        add1(p);
        abs += std::abs(p);
        ++n;
    }
    void add(const ExactSum& o) {
        add1(o.sum);
        add1(o.comp);
        abs += o.abs;
        n += o.n;
    }
    double value() const { return sum + comp; }
};

const char* const kAccName[KD_ACC_N] = {"v*w r", "v*w g", "v*w b", "w", "fallback r", "fallback g",
                                        "fallback b", "cover", "error"};

}  // namespace

// ---- tallies

void AccuracyShadow::Tally::add(double f, double d, double boundU, double tiny, const Where& at, double scale) {
    ++count;
    double err;
    if (std::isfinite(f) && std::isfinite(d)) err = std::abs(f - d);
    else err = f == d ? 0.0 : std::numeric_limits<double>::infinity();
    double s = scale > 0.0 ? scale : std::abs(d);
    if (!std::isfinite(s)) s = 1.0;  // a non-finite reference: err is infinite (or 0 where both agree)
    double ratio;
    if (s <= tiny) {
        ++nearZero;
        if (err > maxAbs || (err == maxAbs && at < absAt)) maxAbs = err, absAt = at;
        ratio = err == 0.0 ? 0.0 : tiny > 0.0 ? err / tiny : std::numeric_limits<double>::infinity();
    } else {
        const double rel = err / s;
        if (rel > maxRel || (rel == maxRel && at < relAt)) maxRel = rel, relAt = at;
        ratio = rel / (boundU * kU);
    }
    if (!(ratio <= 1.0)) ++over;
    if (ratio > worst || (ratio == worst && at < worstAt)) worst = ratio, worstAt = at;
}

void AccuracyShadow::Tally::merge(const Tally& o) {
    count += o.count;
    nearZero += o.nearZero;
    over += o.over;
    skipped += o.skipped;
    if (o.maxRel > maxRel || (o.maxRel == maxRel && o.relAt < relAt)) maxRel = o.maxRel, relAt = o.relAt;
    if (o.maxAbs > maxAbs || (o.maxAbs == maxAbs && o.absAt < absAt)) maxAbs = o.maxAbs, absAt = o.absAt;
    if (o.worst > worst || (o.worst == worst && o.worstAt < worstAt)) worst = o.worst, worstAt = o.worstAt;
}

namespace {
// A log2-domain value compared as the relative error of 2^value.
void addLog2(AccuracyShadow::Tally& t, double lf, double ld, double boundU, const AccuracyShadow::Where& at) {
    t.add(std::exp2(lf - ld), 1.0, boundU, 0.0, at);
}
}  // namespace

AccuracyShadow::AccuracyShadow(int W, int H, uint32_t D, bool cells)
    : W_(W), H_(H), D_(D), cells_(cells) {
    const size_t cells9 = size_t(W) * size_t(H) * KD_ACC_N;
    sum_.assign(cells9, 0.0);
    comp_.assign(cells9, 0.0);
    abs_.assign(cells9, 0.0);
    terms_.assign(cells9, 0u);
    floatDen_.assign(size_t(W) * size_t(H), 0.0);
}

void AccuracyShadow::merge(const Tallies& local) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (int r = 0; r < RowCount; ++r) tallies_[r].merge(local[r]);
}

// ---- setup: Γ(D/2 + 1), π^{D/2}, the unit ball (smath.h)

void AccuracyShadow::checkSetup() {
    Tallies t{};
    const Where at{Where::Dim, {D_}};
    t[SetupGamma].add(kd::kdGammaHalfPlus1(D_), oracle::gammaHalfPlus1(D_), oracle::gammaBoundU(D_), 0.0, at);
    t[SetupPiPow].add(kd::kdPiHalfPow(D_), oracle::piHalfPow(D_), oracle::gammaBoundU(D_), 0.0, at);
    addLog2(t[SetupUnitBall], kd::kdLog2UnitBall(D_), oracle::log2UnitBall(D_), oracle::unitBallBoundU(D_), at);
    merge(t);
}

// ---- node volumes, leaf errors, radii

void AccuracyShadow::checkVolumes(const kd::Wave& w, Row row, Where::Kind kind, Tallies& out) const {
    const uint32_t D = w.params.ip.x;
    for (uint32_t t = 0; t < w.treeCount(); ++t) {
        const uint32_t base = w.field(t, KT_NODE_BASE), count = w.field(t, KT_NODE_COUNT);
        for (uint32_t n = base; n < base + count; ++n) {
            const oracle::Log2Volume v =
                oracle::log2BoxVolume(&w.nlo[size_t(n) * KD_MAXD], &w.nhi[size_t(n) * KD_MAXD], w.params.scale, D);
            const Where at = kind == Where::Stage1Node ? Where{kind, {n - base}}
                                                        : Where{kind, {wave_, subspaceOf_[t], n - base}};
            addLog2(out[row], w.nstat[size_t(n) * 4 + 2], v.log2vol, v.boundU, at);
        }
    }
}

void AccuracyShadow::checkLeafErrors(const kd::Wave& w, uint32_t t, uint32_t vis, Row errRow, Row ftRow,
                                     Where::Kind kind, Tallies& out) const {
    const uint32_t base = w.field(t, KT_NODE_BASE), count = w.field(t, KT_NODE_COUNT);
    const uint32_t gen = w.field(t, KT_GEN);
    for (uint32_t n = base; n < base + count; ++n) {
        if (!isLeaf(w, n)) continue;
        const oracle::LeafError e = oracle::leafError(w, n, vis);
        const Where at = kind == Where::Stage1Node ? Where{kind, {n - base}}
                                                    : Where{kind, {wave_, subspaceOf_[t], n - base, gen}};
        addLog2(out[errRow], w.nstat[size_t(n) * 4], e.log2err, e.errBoundU, at);
        if (!e.empty)
            out[ftRow].add(w.nstat[size_t(n) * 4 + 1], e.ft, e.ftBoundU, 0.0, at,
                           std::max(std::abs(e.ft), double(KD_LEVEL_FLOOR)));
    }
}

void AccuracyShadow::checkStage1(const kd::Wave& w) {
    Tallies t{};
    checkVolumes(w, Stage1Volume, Where::Stage1Node, t);
    checkLeafErrors(w, 0, w.field(0, KT_VIS), Stage1LeafError, Stage1Ft, Where::Stage1Node, t);
    // r² of a stage-1 dart (kdThrowDart with planned = 0: UΩ samples over the leaf).
    const kd::KdParams& P = w.params;
    const uint32_t D = P.ip.x;
    for (uint32_t n = 0; n < w.field(0, KT_NODE_COUNT); ++n) {
        if (!isLeaf(w, n)) continue;
        const float lv = w.nstat[size_t(n) * 4 + 2];
        const float r2 = kd::kdExp2(2.0f * kd::kdLog2Radius(lv, float(P.ip.z), D, P.fp.x));
        const double r2d = std::exp2(2.0 * oracle::log2Radius(lv, double(float(P.ip.z)), D, P.fp.x));
        t[Stage1Radius].add(r2, r2d, oracle::radius2BoundU(lv, double(float(P.ip.z)), D, P.fp.x), kRadiusTiny,
                            Where{Where::Stage1Node, {n}});
    }
    merge(t);
}

void AccuracyShadow::checkBorderRadius(uint32_t subspace, float log2vol, float n, float rho, float ext) {
    Tallies t{};
    const double d = std::exp2(oracle::log2Radius(log2vol, n, D_, rho));
    t[BorderRadius].add(ext, d, oracle::radius2BoundU(log2vol, n, D_, rho), kRadiusTiny,
                        Where{Where::Subspace, {subspace}});
    merge(t);
}

void AccuracyShadow::beginWave(uint32_t wave, const kd::Wave& w) {
    wave_ = wave;
    subspaceOf_.resize(w.treeCount());
    for (uint32_t t = 0; t < w.treeCount(); ++t) subspaceOf_[t] = w.specs[t].subspace;
}

void AccuracyShadow::checkTreeVolumes(const kd::Wave& w) {
    Tallies t{};
    checkVolumes(w, TreeVolume, Where::Node, t);
    merge(t);
}

// ---- a generation's plan (after the pass) and its darts (once it is thrown)

namespace {
bool steeredWave(const kd::Wave& w) { return (w.params.iq.w & KD_FLAG_STEER) != 0u; }

// Stratum `id` of tree t ∩ the core: leaf id (generation.h kdCoreLog2Vol,
// dart.h kdDartStart) or, steered, pixel record id's cell (steer.h kdSteerBounds).
void stratumBox(const kd::Wave& w, kd::Kernels& k, uint32_t t, uint32_t id, float lo[8], float hi[8]) {
    if (steeredWave(w)) {
        const kd::uvec2 p = k.kdSteerPixel(t, id - w.field(t, KT_IMG_BASE));
        for (uint32_t d = 0; d < 8; ++d) k.kdSteerBounds(t, p.x, p.y, d, lo[d], hi[d]);
        return;
    }
    for (uint32_t d = 0; d < 8; ++d) {
        lo[d] = std::max(w.nlo[size_t(id) * KD_MAXD + d], w.treeF[size_t(t) * KD_TREE_F + d]);
        hi[d] = std::min(w.nhi[size_t(id) * KD_MAXD + d], w.treeF[size_t(t) * KD_TREE_F + 8 + d]);
    }
}

// The kernel's log2 volume of the same stratum (scaled units).
float stratumLog2Vol(const kd::Wave& w, kd::Kernels& k, uint32_t t, uint32_t id) {
    if (!steeredWave(w)) return k.kdCoreLog2Vol(t, id);
    const kd::uvec2 p = k.kdSteerPixel(t, id - w.field(t, KT_IMG_BASE));
    return k.kdSteerLog2Vol(t, p.x, p.y);
}
}  // namespace

void AccuracyShadow::checkPlan(const kd::Wave& w, uint32_t t, Tallies& out) const {
    const kd::KdParams& P = w.params;
    const uint32_t D = P.ip.x;
    kd::Kernels k = kernelsOf(w);
    const uint32_t base = k.kdPlanBase(t), L = w.field(t, KT_PLAN_COUNT), gen = w.field(t, KT_GEN);
    uint32_t start = 0;
    for (uint32_t i = 0; i < L; ++i) {
        const uint32_t n = w.nplan[size_t(base + i) * 2], end = w.nplan[size_t(base + i) * 2 + 1];
        const uint32_t darts = end - start;
        start = end;
        float lo[8], hi[8];
        stratumBox(w, k, t, n, lo, hi);
        const Where at{Where::Node, {wave_, subspaceOf_[t], n - base, gen, steeredWave(w) ? 1u : 0u}};
        const float lc = stratumLog2Vol(w, k, t, n);
        const oracle::Log2Volume v = oracle::log2BoxVolume(lo, hi, P.scale, D);
        addLog2(out[PlanCoreVolume], lc, v.log2vol, v.boundU, at);
        if (darts == 0) continue;  // a hole: no dart, no radius
        // kdThrowDart (stage 2): the stratum's planned darts over stratum ∩ core.
        const float r2 = kd::kdExp2(2.0f * kd::kdLog2Radius(lc, float(darts), D, P.fp.x));
        const double r2d = std::exp2(2.0 * oracle::log2Radius(lc, double(darts), D, P.fp.x));
        out[PlanRadius].add(r2, r2d, oracle::radius2BoundU(lc, double(darts), D, P.fp.x), kRadiusTiny, at);
    }
}

void AccuracyShadow::checkGeneration(const kd::Wave& w, uint32_t t, Tallies& out) const {
    const uint32_t g = w.field(t, KT_GEN);
    if (g == 0) return;  // stage-1 samples only: they have no weight
    const kd::KdParams& P = w.params;
    const uint32_t D = P.ip.x;
    kd::Kernels k = kernelsOf(w);
    const uint32_t base = k.kdPlanBase(t), sb = w.field(t, KT_SAMPLE_BASE);
    const uint32_t se = sb + w.field(t, KT_SAMPLE_COUNT);
    // The generation's samples in index order are its darts q = 0, 1, ... (slots
    // are inserted in order), so q gives the stratum and the part (insert.h kdSelect).
    std::vector<uint32_t> mine;
    for (uint32_t s = sb; s < se; ++s)
        if ((w.sflag[s] & KD_S_NEW) != 0u && genOf(w, s) == g) mine.push_back(s);
    if (mine.size() != w.field(t, KT_GEN_SIZE)) {  // a dart refused for capacity (unreachable by sizing)
        out[DartWeight].skipped += mine.size();
        out[DartPartVolume].skipped += mine.size();
        return;
    }
    const double share = double(w.field(t, KT_GEN_SIZE)) / double(w.field(t, KT_BUDGET));
    const uint32_t L = w.field(t, KT_PLAN_COUNT);
    const double Wd = double(P.ir.x), Hd = double(P.ir.y);
    for (uint32_t q = 0; q < mine.size(); ++q) {
        const uint32_t s = mine[q];
        uint32_t lo = 0, hi = L;  // kdStratumOf
        while (lo < hi) {
            const uint32_t mid = lo + (hi - lo) / 2;
            if (w.nplan[size_t(base + mid) * 2 + 1] <= q) lo = mid + 1;
            else hi = mid;
        }
        const uint32_t kIdx = lo;
        const uint32_t end = w.nplan[size_t(base + kIdx) * 2 + 1];
        const uint32_t startK = kIdx == 0 ? 0 : w.nplan[size_t(base + kIdx - 1) * 2 + 1];
        const uint32_t n = w.nplan[size_t(base + kIdx) * 2], darts = end - startK, part = q - startK;
        float blo[8], bhi[8];
        stratumBox(w, k, t, n, blo, bhi);
        const Where at{Where::Sample, {wave_, subspaceOf_[t], s - sb, g, n - base}};
        const double vol = oracle::pixelVolume(blo, bhi, D, Wd, Hd);
        // Weight (insert.h): (kdCorePixelVolume / n) · share: per dimension a
        // difference, a scaling by W or H and a product; then / n, · share, share itself.
        // Steered (steer.h): every dart weighs 1 until the splat; no rounding.
        if (steeredWave(w)) out[DartWeight].add(w.saux[size_t(s) * 4 + 3], 1.0, 1.0, kFlush, at);
        else out[DartWeight].add(w.saux[size_t(s) * 4 + 3], share * vol / double(darts), 3.0 * D + 5.0, kFlush, at);
        // With Poisson tries, the part it was drawn in (dart.h kdStratumPart): its
        // true volume against vol / n. One try places scrambled Sobol points over
        // the whole stratum (lds.h): no part to check.
        if (P.iq.x <= 1u) continue;
        kd::vec4 lo0(0.0f), lo1(0.0f), hi0(0.0f), hi1(0.0f);
        for (uint32_t d = 0; d < D; ++d) {
            k.kdSet(lo0, lo1, d, blo[d]);
            k.kdSet(hi0, hi1, d, bhi[d]);
        }
        if (darts > 1) k.kdStratumPart(lo0, lo1, hi0, hi1, part, darts);
        float plo[8] = {}, phi[8] = {};
        double boundU = 4.0;
        for (uint32_t d = 0; d < D; ++d) {
            plo[d] = k.kdGet(lo0, lo1, d);
            phi[d] = k.kdGet(hi0, hi1, d);
            const double E = double(bhi[d]) - double(blo[d]), e = double(phi[d]) - double(plo[d]);
            // Each plane lo + (hi − lo)·(n1/n) is rounded thrice, relative to the box it cuts
            // (at most the stratum's extent E) and to its own magnitude: 3u·E + u·|plane|.
            if (e < E && e > 0.0)
                boundU += 2.0 * (3.0 * E + std::max(std::abs(double(plo[d])), std::abs(double(phi[d])))) / e;
        }
        out[DartPartVolume].add(oracle::pixelVolume(plo, phi, D, Wd, Hd), vol / double(darts), boundU, kFlush, at);
    }
}

void AccuracyShadow::checkFinishedGenerations(const kd::Wave& w) {
    Tallies t{};
    for (uint32_t tr = 0; tr < w.treeCount(); ++tr) checkGeneration(w, tr, t);
    merge(t);
}

void AccuracyShadow::beforeGenerationPass(const kd::Wave& w, uint32_t t) {
    Tallies local{};
    checkGeneration(w, t, local);
    merge(local);
}

void AccuracyShadow::afterGenerationPass(const kd::Wave& w, uint32_t t) {
    if (w.field(t, KT_OWN_DONE) >= w.field(t, KT_BUDGET)) return;  // the pass was a no-op (generation.h)
    Tallies local{};
    // Steered, generation 1 goes by volume alone and generation 2 by the
    // neighbours' contrast (steer.h: exact min / max, one division, one log2),
    // not Eq. 5–8: no leaf error is computed, none to check.
    if (!steeredWave(w))
        checkLeafErrors(w, t, w.field(t, KT_VIS), PlanLeafError, PlanFt, Where::Node, local);
    checkPlan(w, t, local);
    merge(local);
}

// ---- reconstruction (splat.h): covers, fallback weights, the accumulators

void AccuracyShadow::checkSplat(const kd::Wave& w) {
    const kd::KdParams& P = w.params;
    const uint32_t D = P.ip.x;
    const bool density = (P.iq.w & KD_FLAG_CELLS) == 0u;
    const float Wf = float(P.ir.x), Hf = float(P.ir.y);
    kd::Kernels k = kernelsOf(w);
    const size_t records = w.sspp.size();
    std::vector<ExactSum> exact(records * KD_ACC_N);
    std::vector<Tallies> perTree(w.treeCount());
    // Every term the splat adds, enumerated from the cells rather than by the
    // kernel's walk (so a leaf the walk missed shows as an error): a leaf with
    // survivors adds, in each pixel its cell overlaps (cover > 0): the fallback
    // v·cover/survivors of each survivor, v·w and w of each survivor inside the
    // pixel (density), the cover and log2 error · cover. A tree without survivors
    // adds its core's cover.
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t ti = b; ti < e; ++ti) {
            const uint32_t t = uint32_t(ti);
            Tallies& out = perTree[t];
            const uint32_t base = w.field(t, KT_NODE_BASE), count = w.field(t, KT_NODE_COUNT);
            const uint32_t px0 = w.field(t, KT_PX0), py0 = w.field(t, KT_PY0), pw = w.field(t, KT_PW),
                           ph = w.field(t, KT_PH), img = w.field(t, KT_IMG_BASE);
            const bool empty = w.heapNode[base] == 0u;
            // KD_FLAG_DIRECT_KEEP: the darts in no leaf added v·w and w at their insert.
            for (uint32_t s = w.field(t, KT_SAMPLE_BASE), se = s + w.field(t, KT_SAMPLE_COUNT); s < se; ++s) {
                if ((w.sflag[s] & KD_S_DIRECT) == 0u || (w.sflag[s] & KD_S_NONFINITE) != 0u) continue;
                const uint32_t rx = k.kdPixelX(s) - px0, ry = k.kdPixelY(s) - py0;
                if (rx >= pw || ry >= ph) continue;
                ExactSum* rec = &exact[(img + ry * pw + rx) * KD_ACC_N];
                const float wt = w.saux[size_t(s) * 4 + 3];
                for (uint32_t c = 0; c < 3; ++c) rec[KD_ACC_NUM + c].term(w.sval[size_t(s) * 4 + c], wt);
                rec[KD_ACC_DEN].term(1.0f, wt);
            }
            // Steered pixels with a finite dart are their darts' mean alone (splat.h
            // kdSplatPixel): no cell adds to them; their cover is their volume and
            // their error the one that planned their generation 2 (both added
            // below). `own` is kdSplatPixel's test: a finite dart (weight 1 each)
            // and no underflow of vol / n in kdSteerNormalise.
            const bool steered = steeredWave(w);
            std::vector<uint8_t> own(size_t(pw) * ph, 0);
            std::vector<float> vol(steered ? size_t(pw) * ph : 0);
            for (uint32_t p = 0; p < vol.size(); ++p) {
                const double n = exact[(img + p) * KD_ACC_N + KD_ACC_DEN].value();
                vol[p] = k.kdSteerVolume(t, px0 + p % pw, py0 + p / pw);
                own[p] = n > 0.0 && vol[p] / float(n) >= 1.17549435e-38f;
            }
            for (uint32_t n = base; n < base + count; ++n) {
                if (empty ? n != base : (!isLeaf(w, n) || w.heapNode[n] == 0u)) continue;
                kd::vec4 lo0, lo1, hi0, hi1;
                k.kdEffectiveBox(t, n, lo0, lo1, hi0, hi1);
                float lo[8], hi[8];
                for (uint32_t d = 0; d < 8; ++d) lo[d] = k.kdGet(lo0, lo1, d), hi[d] = k.kdGet(hi0, hi1, d);
                const float voF = k.kdVolOther(lo0, lo1, hi0, hi1);
                double voD = 1.0;
                for (uint32_t d = 2; d < D; ++d) voD *= double(hi[d]) - double(lo[d]);
                const auto span = [](float l, float h, float res, uint32_t p0, uint32_t pn) {
                    const double a = std::floor(double(l) * res) - 1.0, c = std::ceil(double(h) * res) + 1.0;
                    const uint32_t x0 = uint32_t(std::clamp(a, double(p0), double(p0 + pn)));
                    const uint32_t x1 = uint32_t(std::clamp(c, double(p0), double(p0 + pn)));
                    return std::pair<uint32_t, uint32_t>{x0, x1};
                };
                const auto [x0, x1] = span(lo[0], hi[0], Wf, px0, pw);
                const auto [y0, y1] = span(lo[1], hi[1], Hf, py0, ph);
                const uint32_t survivors = w.heapNode[n];
                for (uint32_t py = y0; py < y1; ++py)
                    for (uint32_t px = x0; px < x1; ++px) {
                        if (own[size_t(py - py0) * pw + (px - px0)]) continue;  // span() keeps px, py in the sub-image
                        const float fx = float(px), fy = float(py);
                        // splat.h kdSplatLeafInPixel / kdSplatPixel: (ox · oy) · volOther.
                        const float ox = k.kdOverlap1(lo[0], hi[0], Wf, fx), oy = k.kdOverlap1(lo[1], hi[1], Hf, fy);
                        const float cover = (ox * oy) * voF;
                        const double coverD = oracle::overlap1(lo[0], hi[0], Wf, fx) *
                                              oracle::overlap1(lo[1], hi[1], Hf, fy) * voD;
                        const Where at{Where::Cell, {wave_, subspaceOf_[t], n - base, px, py}};
                        // Relative to the pixel slab in the cell's other dimensions (the
                        // covers of a pixel sum to 1 slab): ox and oy are absolute in pixels.
                        const double oxD = oracle::overlap1(lo[0], hi[0], Wf, fx), oyD = oracle::overlap1(lo[1], hi[1], Hf, fy);
                        const double coverU = oracle::overlap1ErrorU(lo[0], hi[0], Wf, fx) * oyD +
                                              oracle::overlap1ErrorU(lo[1], hi[1], Hf, fy) * oxD +
                                              oxD * oyD * (2.0 + 2.0 * (double(D) - 2.0)) + 2.0;
                        if (coverD > 0.0 || cover > 0.0) out[SplatCover].add(cover, coverD, coverU, kFlush, at, voD);
                        if (!(cover > 0.0f)) continue;
                        ExactSum* rec = &exact[(img + (py - py0) * pw + (px - px0)) * KD_ACC_N];
                        rec[KD_ACC_COVER].term(1.0f, cover);
                        if (empty) continue;
                        rec[KD_ACC_ERR].term(w.nstat[size_t(n) * 4], cover);
                        const float fb = cover / float(survivors);
                        out[SplatFallback].add(fb, coverD / double(survivors), coverU + 1.0, kFlush, at,
                                               voD / double(survivors));
                        for (uint32_t s = w.nlink[size_t(n) * 4 + 1]; s != KD_NONE; s = w.snext[s]) {
                            if (!k.kdSurvives(s)) continue;
                            for (uint32_t c = 0; c < 3; ++c) rec[KD_ACC_FB + c].term(w.sval[size_t(s) * 4 + c], fb);
                            if (density && k.kdPixelX(s) == px && k.kdPixelY(s) == py) {
                                const float wt = w.saux[size_t(s) * 4 + 3];
                                for (uint32_t c = 0; c < 3; ++c)
                                    rec[KD_ACC_NUM + c].term(w.sval[size_t(s) * 4 + c], wt);
                                rec[KD_ACC_DEN].term(1.0f, wt);
                            }
                        }
                    }
            }
            // KD_FLAG_STEER (splat.h kdSteerNormalise): the darts' plain sums became
            // vol × their mean (two more roundings: vol / n and the product) and the
            // weight the cell's volume.
            for (uint32_t p = 0; p < vol.size(); ++p) {
                ExactSum* rec = &exact[(img + p) * KD_ACC_N];
                if (!(rec[KD_ACC_DEN].value() > 0.0)) continue;  // no finite dart: nothing normalised
                if (!own[p]) {  // vol / n underflowed: kdSteerNormalise zeroed the sums
                    for (uint32_t c = 0; c < 3; ++c) rec[KD_ACC_NUM + c] = ExactSum{};
                    rec[KD_ACC_DEN] = ExactSum{};
                    continue;
                }
                const double v = double(vol[p]);
                const double scale = v / rec[KD_ACC_DEN].value();
                for (uint32_t c = 0; c < 3; ++c) {
                    ExactSum& x = rec[KD_ACC_NUM + c];
                    x.sum *= scale;
                    x.comp *= scale;
                    x.abs *= scale;
                    x.n += 2;
                }
                rec[KD_ACC_DEN] = ExactSum{v, 0.0, v, 1};
                float err;
                std::memcpy(&err, &w.simg[(img + p) * KD_IMG_WORDS + KD_IMG_STEER], 4);
                rec[KD_ACC_COVER].term(1.0f, vol[p]);
                rec[KD_ACC_ERR].term(err, vol[p]);
            }
            // Each record against the exact sum of its terms (the accumulator's own
            // rounding: one per product, one per addition, each ≤ u·Σ|terms|).
            for (uint32_t p = 0; p < pw * ph; ++p) {
                const size_t r = img + p;
                const uint32_t* word = &w.simg[r * KD_IMG_WORDS];
                const uint32_t px = px0 + p % pw, py = py0 + p / pw;
                for (uint32_t i = 0; i < KD_ACC_N; ++i) {
                    if (word[KD_IMG_DROPPED] != 0u || (!density && i <= KD_ACC_DEN)) {
                        out[SplatAccumulator].skipped++;
                        continue;
                    }
                    float m;
                    std::memcpy(&m, &word[2 * i], 4);
                    const double f = std::ldexp(double(m), int32_t(word[2 * i + 1]));
                    const ExactSum& x = exact[r * KD_ACC_N + i];
                    if (x.n == 0 && f == 0.0) continue;  // no term, nothing summed: nothing to compare
                    out[SplatAccumulator].add(f, x.value(), double(x.n) + 2.0, 0.0,
                                              Where{Where::Record, {wave_, subspaceOf_[t], px, py, i}}, x.abs);
                }
            }
        }
    }, 1);
    Tallies all{};
    for (const Tallies& t : perTree)
        for (int r = 0; r < RowCount; ++r) all[r].merge(t[r]);
    merge(all);
    // The film's exact sums over every wave, in subspace order (any order would do).
    for (uint32_t t = 0; t < w.treeCount(); ++t) {
        const uint32_t px0 = w.field(t, KT_PX0), py0 = w.field(t, KT_PY0), pw = w.field(t, KT_PW),
                       ph = w.field(t, KT_PH), img = w.field(t, KT_IMG_BASE);
        for (uint32_t p = 0; p < pw * ph; ++p) {
            const size_t r = img + p, q = (size_t(py0 + p / pw) * W_ + px0 + p % pw) * KD_ACC_N;
            const bool dropped = w.simg[r * KD_IMG_WORDS + KD_IMG_DROPPED] != 0u;
            float m;
            std::memcpy(&m, &w.simg[r * KD_IMG_WORDS + 2 * KD_ACC_DEN], 4);
            floatDen_[q / KD_ACC_N] += std::ldexp(double(m), int32_t(w.simg[r * KD_IMG_WORDS + 2 * KD_ACC_DEN + 1]));
            for (uint32_t i = 0; i < KD_ACC_N; ++i) {
                ExactSum acc{sum_[q + i], comp_[q + i], abs_[q + i], terms_[q + i]};
                acc.add(exact[r * KD_ACC_N + i]);
                sum_[q + i] = acc.sum;
                comp_[q + i] = acc.comp;
                abs_[q + i] = dropped ? std::numeric_limits<double>::quiet_NaN() : acc.abs;  // NaN: not comparable
                terms_[q + i] = acc.n;
            }
        }
    }
}

// ---- the image: the host's double sums of the records, divided, rounded to float

void AccuracyShadow::checkImage(const Image& img) {
    Tallies t{};
    const auto weightIt = img.aovs.find("weight");
    for (int y = 0; y < H_; ++y)
        for (int x = 0; x < W_; ++x) {
            const size_t p = size_t(y) * W_ + x, q = p * KD_ACC_N;
            auto value = [&](uint32_t i) { return sum_[q + i] + comp_[q + i]; };
            if (std::isnan(abs_[q])) {
                t[ImagePixel].skipped += 3;
                continue;
            }
            const double den = value(KD_ACC_DEN), cover = value(KD_ACC_COVER);
            const bool useDen = floatDen_[p] > 0.0;  // the host's choice (kdtree_sampler.cpp)
            if (useDen && cells_) {
                t[ImagePixel].skipped += 3;
            } else {
                const uint32_t num = useDen ? KD_ACC_NUM : KD_ACC_FB, by = useDen ? KD_ACC_DEN : KD_ACC_COVER;
                const double byV = useDen ? den : cover;
                for (uint32_t c = 0; c < 3; ++c) {
                    // A pixel whose float records hold Σ w > 0 that the shadow's terms
                    // do not reproduce is a mismatch: d is NaN, the item over its bound.
                    const double d = byV > 0.0 ? value(num + c) / byV
                                     : useDen  ? std::numeric_limits<double>::quiet_NaN()
                                               : 0.0;
                    const double scale = byV > 0.0 ? abs_[q + num + c] / byV : 0.0;
                    // Σ over subspaces of the records (each (n_i + 2)u), one division, one rounding.
                    const double boundU = double(terms_[q + num + c]) + double(terms_[q + by]) + 6.0;
                    // Near 0 below FLT_MIN (less the float error a pixel may carry, so a
                    // value of FLT_MIN itself is compared relatively): the image flushes
                    // such values to 0 (DESIGN.md §5, Image::flushDenormals), so only
                    // their absolute error is compared.
                    t[ImagePixel].add(img.rgb[p * 3 + c], d, boundU, double(kFltMin) * (1.0 - 0x1p-16),
                                      Where{Where::Pixel, {uint32_t(x), uint32_t(y), c}}, scale);
                }
            }
            if (weightIt != img.aovs.end())
                t[ImageWeight].add(weightIt->second[p], cover, double(terms_[q + KD_ACC_COVER]) + 3.0, kFlush,
                                   Where{Where::Pixel, {uint32_t(x), uint32_t(y), 3}}, abs_[q + KD_ACC_COVER]);
        }
    merge(t);
}

// ---- the report

const char* AccuracyShadow::stageOf(Row r) {
    switch (r) {
        case SetupGamma: case SetupPiPow: case SetupUnitBall: return "setup";
        case Stage1Volume: case Stage1LeafError: case Stage1Ft: case Stage1Radius: return "stage1";
        case BorderRadius: return "border";
        case PlanLeafError: case PlanFt: case PlanCoreVolume: case PlanRadius: return "plan";
        case DartWeight: case DartPartVolume: return "darts";
        case TreeVolume: return "tree";
        case SplatCover: case SplatFallback: case SplatAccumulator: return "splat";
        case ImagePixel: case ImageWeight: return "image";
        case RowCount: break;
    }
    return "?";
}

const char* AccuracyShadow::quantityOf(Row r) {
    switch (r) {
        case SetupGamma: return "gamma(D/2+1)";
        case SetupPiPow: return "pi^(D/2)";
        case SetupUnitBall: return "unit ball";
        case Stage1Volume: case TreeVolume: return "log2 volume";
        case Stage1LeafError: case PlanLeafError: return "leaf error";
        case Stage1Ft: case PlanFt: return "f~";
        case Stage1Radius: case PlanRadius: return "radius^2";
        case BorderRadius: return "radius";
        case PlanCoreVolume: return "core log2 volume";
        case DartWeight: return "weight";
        case DartPartVolume: return "part volume";
        case SplatCover: return "cell cover";
        case SplatFallback: return "fallback weight";
        case SplatAccumulator: return "accumulator";
        case ImagePixel: return "pixel value";
        case ImageWeight: return "weight sum";
        case RowCount: break;
    }
    return "?";
}

const char* AccuracyShadow::boundOf(Row r) {
    switch (r) {
        case SetupGamma: case SetupPiPow: return "(D+2)u";
        case SetupUnitBall: return "ln2(8(|lp|+|lg|)+2.9(D+2)+|lv|)u";
        case Stage1Volume: case TreeVolume: case PlanCoreVolume: return "ln2(4.3D+(D+8)S)u, S=sum|log2 e_d|";
        case Stage1LeafError: case PlanLeafError: return "ln2(err. of log2 terms)u";
        case Stage1Ft: case PlanFt: return "((N+2)|Y|+alpha terms)u/L";
        case Stage1Radius: case PlanRadius: case BorderRadius: return "(9+1.39 err(log2 r))u";
        case DartWeight: return "(3D+5)u";
        case DartPartVolume: return "(4+sum 2(3E_d+|x_d|)/e_d)u";
        case SplatCover: return "((|x0|+|x1|)oy+(|y0|+|y1|)ox+2D)u";
        case SplatFallback: return "cover+1u";
        case SplatAccumulator: return "(n+2)u of sum|terms|";
        case ImagePixel: return "(n_num+n_den+6)u";
        case ImageWeight: return "(n+3)u";
        case RowCount: break;
    }
    return "?";
}

std::string AccuracyShadow::describe(Row r, const Where& at) const {
    const auto& v = at.v;
    switch (at.kind) {
        case Where::None: return "";
        case Where::Dim: return fmt::format("D = {}", v[0]);
        case Where::Stage1Node: return fmt::format("stage-1 node {}", v[0]);
        case Where::Subspace: return fmt::format("subspace {}", v[0]);
        case Where::Node:  // v[4]: a steered stratum, a pixel of the sub-image (steer.h)
            return r == TreeVolume ? fmt::format("wave {} subspace {} node {}", v[0], v[1], v[2])
                                   : fmt::format("wave {} subspace {} {} {} generation {}", v[0], v[1],
                                                 v[4] ? "pixel stratum" : "node", v[2], v[3]);
        case Where::Sample:
            return fmt::format("wave {} subspace {} sample {} (generation {}, stratum {})", v[0], v[1], v[2], v[3], v[4]);
        case Where::Cell: return fmt::format("wave {} subspace {} leaf {} pixel ({}, {})", v[0], v[1], v[2], v[3], v[4]);
        case Where::Record:
            return fmt::format("wave {} subspace {} pixel ({}, {}) {}", v[0], v[1], v[2], v[3],
                               v[4] < KD_ACC_N ? kAccName[v[4]] : "?");
        case Where::Pixel:
            return fmt::format("pixel ({}, {}) {}", v[0], v[1], v[2] < 3 ? "rgb"[v[2]] : 'w');
    }
    return "";
}

AccuracyReport AccuracyShadow::report() const {
    std::lock_guard<std::mutex> lock(mutex_);
    AccuracyReport rep;
    rep.enabled = true;
    for (int i = 0; i < RowCount; ++i) {
        const Tally& t = tallies_[i];
        if (t.count == 0 && t.skipped == 0) continue;
        const Row r = Row(i);
        AccuracyRow row;
        row.stage = stageOf(r);
        row.quantity = quantityOf(r);
        row.bound = boundOf(r);
        row.count = t.count;
        row.maxRel = std::max(0.0, t.maxRel);
        row.whereRel = t.maxRel >= 0.0 ? describe(r, t.relAt) : "";
        row.nearZero = t.nearZero;
        row.maxAbs = std::max(0.0, t.maxAbs);
        row.whereAbs = t.maxAbs >= 0.0 ? describe(r, t.absAt) : "";
        row.worstRatio = std::max(0.0, t.worst);
        row.whereRatio = t.worst >= 0.0 ? describe(r, t.worstAt) : "";
        row.overBound = t.over;
        row.skipped = t.skipped;
        rep.rows.push_back(row);
    }
    return rep;
}

}  // namespace kdar::sampler

namespace kdar {

std::string formatAccuracyTable(const AccuracyReport& report) {
    std::string out = fmt::format("{:<7} {:<17} {:>9} {:>10} {:>9} {:>10} {:>9} {:>5}  {}\n", "stage", "quantity",
                                  "count", "max rel", "near 0", "max abs", "err/bound", "over", "where (max rel)");
    for (const AccuracyRow& r : report.rows) {
        out += fmt::format("{:<7} {:<17} {:>9} {:>10.3g} {:>9} {:>10.3g} {:>9.3g} {:>5}  {}", r.stage, r.quantity,
                           r.count, r.maxRel, r.nearZero, r.maxAbs, r.worstRatio, r.overBound,
                           r.whereRel.empty() ? r.whereAbs : r.whereRel);
        if (r.skipped > 0) out += fmt::format(" [{} not compared]", r.skipped);
        out += "\n";
    }
    return out;
}

}  // namespace kdar
