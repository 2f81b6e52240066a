// accuracy_oracle.h — the accuracy shadow's double-precision oracle: the kd-tree
// kernels' pure formulas (shaders/kdtree/smath.h, tree_nodes.h, generation.h,
// splat.h) evaluated in double from the same float inputs the float path had,
// each with its a-priori bound on the float path's error (docs/limits.md,
// "Float error, measured by the accuracy shadow").
//
// The oracle is a checker, not a second implementation that must agree bit for
// bit: it may use the C library (std::log2, std::exp2, std::tgamma), and it
// follows the formula as DESIGN.md states it (Γ from tgamma, not the recurrence
// of Eq. 3; α = e^{-q²}, not 2^{-q²·KD_INV_LN2f}), so the float path's rounded
// constants count as its error too. The clamps and floors that are part of a
// formula's definition (KD_LEVEL_FLOOR, the 2^100 bound on Y, the F_dep clamp)
// are kept; the flushes of values below FLT_MIN are not (their effect is an
// absolute error below FLT_MIN, reported as such).
//
// A twin here must follow its header: a change of the formula in
// shaders/kdtree/ that is not made here shows up as an error far over its bound
// in tests/accuracy_shadow_test.cpp (the shadow on ordinary renders).
//
// Bounds are in units of u = 2^-24 (float's unit roundoff), first order, from
// each item's own size; the derivations are in docs/limits.md. kdLog2 and kdExp2
// are within 4 ulp (tests/kdtree_math_test.cpp): an absolute log2 error of at
// most 8u·|result|, a relative exp2 error of at most 8u.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "cpu_reference/kdtree/kd_wave.h"

namespace kdar::sampler::oracle {

constexpr double kU = 0x1p-24;  // u = 2^-24
constexpr double kLn2 = 0.69314718055994530942;
constexpr double kInvLn2 = 1.44269504088896340736;
constexpr double kPi = 3.14159265358979323846;

// ---- smath.h: Γ(D/2 + 1), π^{D/2}, the unit ball, the Poisson radius (Eq. 2–4).
inline double gammaHalfPlus1(uint32_t D) { return std::tgamma(double(D) / 2.0 + 1.0); }
inline double piHalfPow(uint32_t D) { return std::pow(kPi, double(D) / 2.0); }
inline double log2UnitBall(uint32_t D) { return std::log2(piHalfPow(D)) - std::log2(gammaHalfPlus1(D)); }
// Bounds (relative, in u) of kdGammaHalfPlus1 / kdPiHalfPow: ⌈D/2⌉ roundings of
// the recurrence and the rounded constants sqrt(pi), pi.
inline double gammaBoundU(uint32_t D) { return double(D) + 2.0; }
// The unit ball's volume from kdLog2UnitBall: two kdLog2 of the two inputs above
// and their difference, as a relative error of V_D.
inline double unitBallBoundU(uint32_t D) {
    const double lp = std::abs(std::log2(piHalfPow(D))), lg = std::abs(std::log2(gammaHalfPlus1(D)));
    return kLn2 * (8.0 * (lp + lg) + kInvLn2 * 2.0 * gammaBoundU(D) + std::abs(lp - lg)) + 1.0;
}

// log2 r(vol, n) = log2(2ρ) + (log2 vol − log2 n − log2 V_D) / D for the float
// log2 volume the kernel was given (kdLog2Radius).
inline double log2Radius(double log2vol, double n, uint32_t D, double rho) {
    return std::log2(2.0 * rho) + (log2vol - std::log2(std::max(n, 1.0)) - log2UnitBall(D)) / double(D);
}
// Relative error bound (u) of kdExp2(2·kdLog2Radius(...)) (r²; r itself has
// half the exponent error, so the same bound holds for kdExp2(kdLog2Radius)).
inline double radius2BoundU(double log2vol, double n, uint32_t D, double rho) {
    const double ln = std::log2(std::max(n, 1.0)), lb = log2UnitBall(D);
    const double l = log2vol - ln - lb, l2r = log2Radius(log2vol, n, D, rho);
    const double abs = (8.0 * ln + kInvLn2 * unitBallBoundU(D) + std::abs(log2vol) + std::abs(log2vol - ln) +
                        std::abs(l)) / double(D) +
                       std::abs(l) / double(D) + 8.0 * std::abs(std::log2(2.0 * rho)) + std::abs(l2r) + 1.0;
    return 8.0 + 2.0 * kLn2 * abs + 1.0;
}

// ---- volumes of boxes given by float bounds (exact differences in double).
// log2 of the scaled volume Σ_d log2((hi_d − lo_d)·scale_d) (kdNodeLog2Vol,
// kdCoreLog2Vol) and its bound: per dimension a rounded difference and product
// and a kdLog2 (8u·|t_d|), then D − 1 float additions of partial sums (u·Σ|t|
// each), as a relative error of the volume (ln 2 · the log2 error).
struct Log2Volume {
    double log2vol = 0.0;
    double boundU = 0.0;
};
inline Log2Volume log2BoxVolume(const float* lo, const float* hi, const float* scale, uint32_t D) {
    Log2Volume v;
    double sumAbs = 0.0;
    for (uint32_t d = 0; d < D; ++d) {
        const double t = std::log2((double(hi[d]) - double(lo[d])) * double(scale[d]));
        v.log2vol += t;
        sumAbs += std::abs(t);
    }
    v.boundU = kLn2 * (3.0 * kInvLn2 * D + (double(D) + 8.0) * sumAbs) + 1.0;
    return v;
}

// Volume in pixel units (x, y in pixels, the other dimensions in [0,1)) of a box
// (kdCorePixelVolume): no flush, no rounding but double's.
inline double pixelVolume(const float* lo, const float* hi, uint32_t D, double W, double H) {
    double v = 1.0;
    for (uint32_t d = 0; d < D; ++d) {
        double e = std::max(0.0, double(hi[d]) - double(lo[d]));
        if (d == 0) e *= W;
        if (d == 1) e *= H;
        v *= e;
    }
    return v;
}

// kdOverlap1 in double: overlap of [lo, hi)·res with pixel [p, p + 1). Its float
// twin rounds lo·res and hi·res and subtracts them, so its absolute error (in
// pixels) is up to u·(|lo·res| + |hi·res| + overlap): ulp(res) for a cell near the
// image's far edge, whatever the cell's width (overlap1ErrorU gives the factor).
inline double overlap1(float lo, float hi, float res, float p) {
    const double a = double(lo) * double(res), b = double(hi) * double(res);
    const double o = std::min(b, double(p) + 1.0) - std::max(a, double(p));
    return o > 0.0 ? o : 0.0;
}
inline double overlap1ErrorU(float lo, float hi, float res, float p) {
    const double a = double(lo) * double(res), b = double(hi) * double(res);
    const double ua = a > double(p) - 1.0 ? std::abs(a) : 0.0, ub = b < double(p) + 2.0 ? std::abs(b) : 0.0;
    return ua + ub + overlap1(lo, hi, res, p);
}

// ---- tree_nodes.h, kdLeafError (Eq. 5–8) over the samples visible below vis.
struct LeafError {
    bool empty = false;     // no visible values: the error density is inherited
    double log2err = 0.0;   // nstat.x
    double ft = 0.0;        // nstat.y (the smoothed level f~), when !empty
    double level = 0.0;     // max(|f~|, |mean|, KD_LEVEL_FLOOR)
    double errBoundU = 0.0; // bound of the relative error of ε = 2^log2err
    double ftBoundU = 0.0;  // bound of |f~ − f~_float| / max(|f~|, KD_LEVEL_FLOOR)
};

// Reads the leaf's samples and its parent's f~ as the float path left them.
inline LeafError leafError(const kd::Wave& w, uint32_t n, uint32_t vis) {
    const kd::KdParams& P = w.params;
    auto visible = [&](uint32_t s) {
        return (w.sflag[s] & KD_S_EVAL) != 0u && (w.sflag[s] & KD_S_NONFINITE) == 0u &&
               ((w.sflag[s] & KD_S_GEN_MASK) >> KD_S_GEN_SHIFT) < vis;
    };
    const double yMax = double(1.26765060e30f);
    auto errY = [&](uint32_t s) { return std::clamp(double(w.sval[size_t(s) * 4 + 3]) * double(P.fp.w), -yMax, yMax); };
    LeafError r;
    uint32_t N = 0;
    double sumY = 0.0, sumAbsY = 0.0, sumInvD = 0.0, sumVx = 0.0, sumVy = 0.0;
    for (uint32_t s = w.nlink[size_t(n) * 4 + 1]; s != KD_NONE; s = w.snext[s]) {
        if (!visible(s)) continue;
        ++N;
        const double y = errY(s);
        sumY += y;
        sumAbsY += std::abs(y);
        const float dep = w.saux[size_t(s) * 4];
        const double inv = dep > 1.0e-20f ? 1.0 / double(dep) : (dep > 0.0f ? double(1.0e20f) : 0.0);
        sumInvD += std::min(inv, double(1.0e20f));
        sumVx += std::min(std::abs(double(w.saux[size_t(s) * 4 + 1])), double(1.0e6f));
        sumVy += std::min(std::abs(double(w.saux[size_t(s) * 4 + 2])), double(1.0e6f));
    }
    const double log2vol = w.nstat[size_t(n) * 4 + 2];
    const uint32_t par = w.nlink[size_t(n) * 4 + 3];
    if (N == 0) {
        r.empty = true;
        r.log2err = double(w.nstat[size_t(n) * 4 + 3]) + log2vol;
        r.errBoundU = kLn2 * std::abs(r.log2err) + 1.0;
        return r;
    }
    const double invN = 1.0 / double(N);
    const double mean = sumY * invN, meanAbs = sumAbsY * invN;
    double ft = mean, ref = mean;
    double pft = 0.0, alpha = 1.0, q = 0.0, ratio = 1.0;
    if (par != KD_NONE) {
        pft = w.nstat[size_t(par) * 4 + 1];
        ratio = std::exp2(std::clamp(log2vol - double(P.fp.z), -40.0, 40.0));
        q = 2.0 * (ratio - 1.0);
        alpha = std::exp(-(q * q));
        ft = pft * (1.0 - alpha) + mean * alpha;
        if (N == 1) ref = pft;
    }
    const double level = std::max(std::max(std::abs(ft), std::abs(mean)), double(KD_LEVEL_FLOOR));
    double dev = 0.0;
    for (uint32_t s = w.nlink[size_t(n) * 4 + 1]; s != KD_NONE; s = w.snext[s])
        if (visible(s)) dev += std::abs(errY(s) - ref);
    const double rel = std::min((dev * invN) / level, double(1.0e12f));
    double l = log2vol + std::log2(rel + double(KD_ERR_FLOOR));

    // Bounds (u). f~: the float sum of N values (N−1 roundings of partial sums ≤ Σ|Y|),
    // the mean, and α from two kdExp2 (8u each, the first with an input rounded to
    // u·|log2vol − φ|): q = 2(ratio − 1) cancels near vol = φ, so α's error is
    // carried absolutely into f~ = pf(1 − α) + mean·α.
    const double dMean = (double(N) + 2.0) * meanAbs;  // × u: absolute error of the float mean
    double dFt = dMean;
    if (par != KD_NONE) {
        const double dRatio = ratio * (8.0 + kLn2 * (std::abs(log2vol - double(P.fp.z)) + 1.0));
        const double dQ2 = 4.0 * std::abs(q) * dRatio + q * q + 1.0;
        const double dAlpha = alpha * (kLn2 * kInvLn2 * dQ2 + 9.0);
        dFt = std::abs(pft - mean) * dAlpha + 3.0 * (std::abs(pft) + std::abs(mean)) + alpha * dMean;
    }
    r.ftBoundU = dFt / std::max(std::abs(ft), double(KD_LEVEL_FLOOR)) + 1.0;
    // rel = Σ|Y − ref| / N / level: the reference's error counts N times over the
    // N terms, the sum's own roundings (N + 2)·rel, the level's relative error rel
    // times; (rel + 0.5) then goes through kdLog2 and the additions of log2 terms.
    const double dRef = (par != KD_NONE && N == 1) ? 0.0 : dMean;
    const double dLevel = (std::abs(ft) >= std::abs(mean) ? dFt : dMean) / level + 1.0;
    const double dRel = dRef / level + (double(N) + 3.0) * rel + rel * dLevel + 2.0;  // × u, absolute
    double absL = kInvLn2 * dRel / (rel + double(KD_ERR_FLOOR)) + 8.0 * std::abs(std::log2(rel + double(KD_ERR_FLOOR)));
    double sumL = std::abs(log2vol) + std::abs(l);
    if ((P.iq.w & KD_FLAG_FDEP) != 0u) {
        const double a = 1.0 / double(P.fq.y), b = sumInvD * invN;
        const double cocRaw = std::abs(a - b) * double(P.fq.x);
        const double coc = std::clamp(cocRaw, 1.0, 64.0);
        // the difference of 1/focal and the mean of 1/depth cancels near focus
        const double cond = cocRaw > 1.0 ? (std::abs(a) + (double(N) + 3.0) * std::abs(b)) * double(P.fq.x) / cocRaw : 0.0;
        absL += kInvLn2 * (cond + 3.0) + 8.0 * std::log2(coc);
        l -= std::log2(coc);
        sumL += std::abs(l);
    }
    if ((P.iq.w & KD_FLAG_FMOT) != 0u) {
        const uint32_t td = P.iq.z;
        const double text = double(w.nhi[size_t(n) * KD_MAXD + td]) - double(w.nlo[size_t(n) * KD_MAXD + td]);
        const double mot = (sumVx * invN + sumVy * invN) * text;
        const double m = std::min(mot, 63.0);
        absL += kInvLn2 * (double(N) + 6.0) * m / (1.0 + m) + 8.0 * std::log2(1.0 + m);
        l += std::log2(1.0 + m);
        sumL += std::abs(l);
    }
    absL += sumL + 2.0;  // the float additions of the log2 terms
    r.log2err = l;
    r.ft = ft;
    r.level = level;
    r.errBoundU = kLn2 * absL + 1.0;
    return r;
}

}  // namespace kdar::sampler::oracle
