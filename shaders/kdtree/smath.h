// smath.h — software log2/exp2 and the Poisson radius of Eq. 2–4 (paper §5.1),
// written once for GLSL and C++ from + - * / and bit operations (DESIGN.md §5).
//
// Not a kernel: pure functions, no buffers. Every result is a function of the
// arguments only, bit-identical wherever IEEE + - * / are (VULKAN-FACTS.md).
// Denormals never appear: inputs below FLT_MIN are treated as FLT_MIN, outputs
// below 2^-125 are flushed to 0, outputs at or above 2^127.5 saturate to FLT_MAX.
#ifndef KDAR_KDTREE_SMATH_H
#define KDAR_KDTREE_SMATH_H
#include "../prelude.h"
#include "../tracer/tmath.h"

#define KD_LOG2_ZERO (-1.0e9f)   // kdLog2 of a value <= 0: a finite "minus infinity"
#define KD_FLT_MAX 3.40282347e38f
#define KD_INV_LN2 1.44269504f

// log2(x) for finite x > 0 (tracer/tmath.h trLog2: x = 2^e · m, m in
// [sqrt(1/2), sqrt(2)), ln m = 2 atanh(z), series to z^13, truncation < 2^-36
// relative; measured bound: see kdtree_math_test.cpp); KD_LOG2_ZERO for x <= 0.
KDAR_FN PRECISE float kdLog2(float x) {
    if (!(x > 0.0f)) return KD_LOG2_ZERO;
    return trLog2(x);
}

// 2^x. x = n + f, n = round(x), f in [-1/2, 1/2]; 2^f = e^(f ln 2) by its
// Taylor series to degree 8 (truncation < 6e-9 relative).
KDAR_FN PRECISE float kdExp2(float x) {
    if (!(x > -125.0f)) return 0.0f;  // also catches NaN: never produced, kept out
    if (x >= 127.5f) return KD_FLT_MAX;
    PRECISE float n = floor(x + 0.5f);
    PRECISE float t = (x - n) * 0.693147181f;
    PRECISE float p = 1.0f + t * (1.0f / 8.0f);
    p = 1.0f + t * (1.0f / 7.0f) * p;
    p = 1.0f + t * (1.0f / 6.0f) * p;
    p = 1.0f + t * (1.0f / 5.0f) * p;
    p = 1.0f + t * (1.0f / 4.0f) * p;
    p = 1.0f + t * (1.0f / 3.0f) * p;
    p = 1.0f + t * (1.0f / 2.0f) * p;
    p = 1.0f + t * p;
    int ni = int(n);
    float scale = uintBitsToFloat(uint(ni + 127) << 23u);
    PRECISE float r = p * scale;
    if (r < 1.17549435e-38f) r = 0.0f;
    return r;
}

// A value as the kd kernels store it: denormals flushed to 0 (DESIGN.md §5: a
// GPU may flush them where the CPU keeps them; the accumulators keep every
// normal float, accum.h). Used wherever an outside value (the integrand's
// radiance, depth, velocity) enters a buffer.
KDAR_FN float kdFlushDenormal(float v) { return abs(v) < 1.17549435e-38f ? 0.0f : v; }

// Γ(D/2 + 1) by the recurrence of Eq. 3: Γ(1) = 1, Γ(1/2) = sqrt(pi).
KDAR_FN PRECISE float kdGammaHalfPlus1(uint D) {
    PRECISE float g = ((D & 1u) == 1u) ? 1.77245385f : 1.0f;  // Γ(1/2) or Γ(1)
    PRECISE float x = ((D & 1u) == 1u) ? 0.5f : 1.0f;
    float target = float(D) * 0.5f + 1.0f;
    while (x + 0.5f < target) {  // step by one: Γ(x+1) = x Γ(x)
        g = g * x;
        x = x + 1.0f;
    }
    return g;
}

// pi^(D/2).
KDAR_FN PRECISE float kdPiHalfPow(uint D) {
    PRECISE float p = ((D & 1u) == 1u) ? 1.77245385f : 1.0f;
    for (uint i = 0u; i < D / 2u; ++i) p = p * 3.14159265f;
    return p;
}

// log2 of the volume of the unit D-ball, pi^(D/2) / Γ(D/2+1).
KDAR_FN float kdLog2UnitBall(uint D) {
    return kdLog2(kdPiHalfPow(D)) - kdLog2(kdGammaHalfPlus1(D));
}

// log2 r(vol, n) = log2(2 rho) + (log2 vol - log2 n - log2 V_D) / D  (Eq. 2, 4):
// r = rho · 2 · (vol · Γ(D/2+1) / (pi^(D/2) · n))^(1/D). Volumes in log2, so a
// leaf of volume 2^-200 still has a finite, ordered radius.
KDAR_FN PRECISE float kdLog2Radius(float log2vol, float n, uint D, float rho) {
    PRECISE float l = log2vol - kdLog2(max(n, 1.0f)) - kdLog2UnitBall(D);
    return kdLog2(2.0f * rho) + l / float(D);
}

#endif
