// accum.h — the reconstruction's accumulator: sums of products x·y kept as
// m·2^e (float m, int e), so that one pixel can hold any value a float can,
// from 2^-126 to FLT_MAX, whatever its neighbours hold (DESIGN.md §5; docs/
// sampler.md "Accumulator"). Shared by GLSL and C++; pure functions.
//
// x·y is formed from the two mantissas (in [1,2), product in [1,4), rounded
// once) and the sum of the two exponents, so it never overflows or underflows
// even when the true product lies outside float's range (a value of 1e-30 with
// a weight of 2^-60). Adding a term rescales by exact powers of two: the sum
// moves to the larger exponent; a part more than 2^-60 below the larger one is
// dropped (it is below float precision of the result anyway). Each pixel is summed
// by one invocation in a fixed order (splat.h), so the result does not depend on
// scheduling, and every operation is exact or correctly rounded: the CPU and
// the shader give the same bits.
#ifndef KDAR_KDTREE_ACCUM_H
#define KDAR_KDTREE_ACCUM_H
#include "../prelude.h"

#define KD_ACC_DROP (-60)  // a part below 2^-60 of the sum's scale is dropped

// Accumulators of one pixel record (KD_IMG_WORDS words at (imgBase + p)·KD_IMG_WORDS:
// word 2i = float bits of m, 2i+1 = int bits of e, for accumulator i). The splat
// (splat.h) writes them; with KD_FLAG_DIRECT the darts' inserts (insert.h) have
// added KD_ACC_NUM and KD_ACC_DEN before it.
#define KD_ACC_NUM 0u      // 0..2: Σ v·w over the pixel's survivors (r, g, b)
#define KD_ACC_DEN 3u      // Σ w
#define KD_ACC_FB 4u       // 4..6: fallback, Σ leaf mean · overlap
#define KD_ACC_COVER 7u    // Σ overlap of the cells with the pixel slab (1 when they tile it)
#define KD_ACC_ERR 8u      // Σ log2 error · overlap
#define KD_ACC_N 9u
#define KD_IMG_DROPPED 18u // word: survivors not reconstructed here (coincident cells, stack)
#define KD_IMG_STEER 19u   // KD_FLAG_STEER: float, the log2 error (neighbour contrast × volume)
                           // that planned the pixel's generation 2 (steer.h; KD_LOG2_ZERO, as
                           // Wave::allocate writes it, where none was planned)
#define KD_IMG_YMAX 20u    // KD_FLAG_STEER: floats, the largest and the least luminance of the
#define KD_IMG_YMIN 21u    // pixel's finite darts (steer.h reads generation 1's)
#define KD_IMG_WORDS 22u

// v·2^k for -126 < k <= 0 (exact unless the result falls below FLT_MIN: then 0).
KDAR_FN PRECISE float kdScale2(float v, int k) {
    if (k <= KD_ACC_DROP) return 0.0f;
    PRECISE float r = v * uintBitsToFloat(uint(k + 127) << 23u);
    if (abs(r) < 1.17549435e-38f) r = 0.0f;
    return r;
}

// Exponent of a normal float (x != 0, not denormal): x = ±1.f · 2^e.
KDAR_FN int kdExponentOf(float x) { return int((floatBitsToUint(x) >> 23u) & 0xFFu) - 127; }
// The mantissa with the sign: x · 2^-e, |result| in [1, 2).
KDAR_FN float kdMantissaOf(float x) { return uintBitsToFloat((floatBitsToUint(x) & 0x807FFFFFu) | 0x3F800000u); }
KDAR_FN bool kdNormalOrZero(float x) { return x == 0.0f || abs(x) >= 1.17549435e-38f; }

// (m, e) += x · y for finite x and y >= 0. Zeros add nothing; denormal inputs
// count as 0 (they never reach here: values and weights are flushed first).
KDAR_FN void kdAccAdd(INOUT(float) m, INOUT(int) e, float x, float y) {
    if (x == 0.0f || !(y > 0.0f) || abs(x) < 1.17549435e-38f || y < 1.17549435e-38f) return;
    PRECISE float p = kdMantissaOf(x) * kdMantissaOf(y);
    int et = kdExponentOf(x) + kdExponentOf(y);
    if (m == 0.0f) {
        m = p;
        e = et;
        return;
    }
    if (et > e) {
        m = kdScale2(m, e - et);
        e = et;
    }
    PRECISE float s = m + kdScale2(p, et - e);
    m = s;
    if (m == 0.0f) e = 0;
}

#endif
