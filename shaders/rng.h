// rng.h — counter-based random numbers (DESIGN.md §5).
//
// A random number is a pure function of (seed, stream, index, purpose): the
// PCG4D hash of Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 2020.
// No state is carried between samples, so results never depend on thread or
// dispatch order. Integer operations only: bit-identical on every device.
//   stream  — e.g. a subspace id (stage 2) or a pixel/tile id
//   index   — sample index within the stream
//   purpose — which random quantity (RNG_* below), plus a per-purpose counter
#ifndef KDAR_RNG_H
#define KDAR_RNG_H
#include "prelude.h"

// Purposes: disjoint high bytes so that a purpose's counter (low bits) can
// never collide with another purpose.
#define RNG_SAMPLE_DIM   0x01000000u  // + dimension: coordinates of a sample
#define RNG_LIGHT_PICK   0x02000000u  // which light a sample shades with
#define RNG_DART         0x03000000u  // + try * 8 + dim: dart candidates
#define RNG_SEEDING      0x04000000u  // + dim: stage-1 coarse samples
#define RNG_SCRAMBLE     0x05000000u  // + dim: per-pixel Owen scramble seeds (sobol sampler)
#define RNG_STRATA       0x06000000u  // + 4·group (+1, +2): strata permutation, jitter (stratified sampler)
#define RNG_LDS          0x07000000u  // + generation·8 (+1): Owen scramble seeds of a stratum's Sobol darts (kd-tree, 4 per hash)
#define RNG_MDAS         0x08000000u  // + dim: mdas baseline, stream = sample index; index 0 (initial) or candidate
#define RNG_ALPHA        0x09000000u  // the alpha (cut-out) test of a ray (tracer/alpha.h, keyed by the ray's bits)
#define RNG_ALPHA_POINT  0x0A000000u  // the alpha mask of an area light's point (tracer/alpha.h, keyed by its bits)
#define RNG_PLAN         0x0B000000u  // + colour: the offset of a kd-tree generation's cumulative rounding (index = generation)
#define RNG_MISC         0x0F000000u

KDAR_FN uvec4 pcg4d(uvec4 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    v = v ^ (v >> 16u);
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    return v;
}

// 24 random bits scaled to [0, 1): exact in float, never 1.0.
KDAR_FN float rngToUnitFloat(uint bits) {
    return float(bits >> 8u) * (1.0f / 16777216.0f);
}

KDAR_FN uint rngUint(uint seed, uint stream, uint index, uint purpose) {
    return pcg4d(uvec4(seed, stream, index, purpose)).x;
}

KDAR_FN float rngFloat(uint seed, uint stream, uint index, uint purpose) {
    return rngToUnitFloat(rngUint(seed, stream, index, purpose));
}

#endif
