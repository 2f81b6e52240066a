// noise.h — pbrt-v4's Perlin noise (util/noise.cpp: Noise, FBm, Turbulence)
// and the procedural textures built on it (fbm, wrinkled, windy, marble, dots).
//
// Noise is Perlin's gradient noise: at each corner of the unit lattice cell
// around p one of 12 gradients (hashed by Perlin's permutation, which the host
// stores as 256 floats in kdarImages at `perm`: host/tracer/perlin.cpp) dotted
// with the offset from that corner, blended by 6t⁵ − 15t⁴ + 10t³. It is 0 at
// every lattice point. Only +, −, ×, floor and table reads: the same bits on
// both devices.
//
// kdar has no ray differentials, so FBm and Turbulence take pbrt's branch for
// a zero footprint: every one of maxOctaves octaves is summed (pbrt fades the
// octaves finer than a pixel's footprint to their mean; kdar's pixel samples
// integrate them instead), and Turbulence adds pbrt's 0.2·ω^octaves for the
// octave beyond the last (Lerp(SmoothStep(0), 0.2, |N|) = 0.2).
//
// Needs, supplied by the includer: the buffer kdarImages.
#ifndef KDAR_TRACER_NOISE_H
#define KDAR_TRACER_NOISE_H
#include "../prelude.h"
#include "tmath.h"

#define TR_NOISE_MAX_OCTAVES 32u  // the host refuses more (pbrt has no limit; beyond ~30 the octaves are below float resolution)

KDAR_FN uint trNoisePerm(uint perm, uint i) { return uint(kdarImages[perm + (i & 255u)]); }

// pbrt's Grad: gradient h & 15 of the corner (x, y, z) dotted with (dx, dy, dz).
KDAR_FN PRECISE float trNoiseGrad(uint perm, uint x, uint y, uint z, float dx, float dy, float dz) {
    uint h = trNoisePerm(perm, trNoisePerm(perm, trNoisePerm(perm, x) + y) + z) & 15u;
    PRECISE float u = h < 8u || h == 12u || h == 13u ? dx : dy;
    PRECISE float v = h < 4u || h == 12u || h == 13u ? dy : dz;
    return ((h & 1u) != 0u ? -u : u) + ((h & 2u) != 0u ? -v : v);
}

// 6t⁵ − 15t⁴ + 10t³, in pbrt's order of terms.
KDAR_FN PRECISE float trNoiseWeight(float t) {
    PRECISE float t3 = t * t * t;
    PRECISE float t4 = t3 * t;
    return (6.0f * (t4 * t) - 15.0f * t4) + 10.0f * t3;
}

// A coordinate reduced as pbrt's fmod(x, 2^30) reduces it (exactly: the lattice
// repeats every 256 cells, and 2^30 is a multiple), split into its cell
// (mod 256) and the offset in [0, 1). NaN and ±inf: cell 0, offset 0.
KDAR_FN PRECISE float trNoiseCell(float x, OUT(uint) cell) {
    PRECISE float r = x;
    if (!(abs(r) < 1.0e30f)) r = 0.0f;
    if (!(abs(r) < 1073741824.0f)) r = r - 1073741824.0f * floor(r * (1.0f / 1073741824.0f));  // into [0, 2^30]
    if (!(r < 1073741824.0f)) r = 0.0f;
    PRECISE float f = floor(r);
    // floor(r) mod 256, also for negative r (two's complement & 255, as pbrt's int).
    PRECISE float m = f - 256.0f * floor(f * (1.0f / 256.0f));
    cell = uint(m) & 255u;
    return r - f;
}

KDAR_FN PRECISE float trNoise(uint perm, vec3 p) {
    uint ix;
    uint iy;
    uint iz;
    PRECISE float dx = trNoiseCell(p.x, ix);
    PRECISE float dy = trNoiseCell(p.y, iy);
    PRECISE float dz = trNoiseCell(p.z, iz);
    PRECISE float w000 = trNoiseGrad(perm, ix, iy, iz, dx, dy, dz);
    PRECISE float w100 = trNoiseGrad(perm, ix + 1u, iy, iz, dx - 1.0f, dy, dz);
    PRECISE float w010 = trNoiseGrad(perm, ix, iy + 1u, iz, dx, dy - 1.0f, dz);
    PRECISE float w110 = trNoiseGrad(perm, ix + 1u, iy + 1u, iz, dx - 1.0f, dy - 1.0f, dz);
    PRECISE float w001 = trNoiseGrad(perm, ix, iy, iz + 1u, dx, dy, dz - 1.0f);
    PRECISE float w101 = trNoiseGrad(perm, ix + 1u, iy, iz + 1u, dx - 1.0f, dy, dz - 1.0f);
    PRECISE float w011 = trNoiseGrad(perm, ix, iy + 1u, iz + 1u, dx, dy - 1.0f, dz - 1.0f);
    PRECISE float w111 = trNoiseGrad(perm, ix + 1u, iy + 1u, iz + 1u, dx - 1.0f, dy - 1.0f, dz - 1.0f);
    PRECISE float wx = trNoiseWeight(dx);
    PRECISE float wy = trNoiseWeight(dy);
    PRECISE float wz = trNoiseWeight(dz);
    PRECISE float x00 = trLerp(w000, w100, wx);
    PRECISE float x10 = trLerp(w010, w110, wx);
    PRECISE float x01 = trLerp(w001, w101, wx);
    PRECISE float x11 = trLerp(w011, w111, wx);
    PRECISE float y0 = trLerp(x00, x10, wy);
    PRECISE float y1 = trLerp(x01, x11, wy);
    return trLerp(y0, y1, wz);
}

// pbrt's FBm (turbulence = false) and Turbulence (true) of a zero footprint:
// Σ_{i < octaves} ω^i N(1.99^i p), |N| for turbulence, which adds 0.2·ω^octaves.
KDAR_FN PRECISE float trFractalNoise(uint perm, vec3 p, float omega, uint octaves, bool turbulence) {
    PRECISE float sum = 0.0f;
    PRECISE float lambda = 1.0f;
    PRECISE float o = 1.0f;
    uint n = min(octaves, TR_NOISE_MAX_OCTAVES);
    for (uint i = 0u; i < n; i = i + 1u) {
        PRECISE float v = trNoise(perm, p * lambda);
        sum = sum + o * (turbulence ? abs(v) : v);
        lambda = lambda * 1.99f;
        o = o * omega;
    }
    if (turbulence) sum = sum + o * 0.2f;
    return sum;
}

// pbrt's MarbleTexture's nine colours (a constant array indexed by a variable
// is slow on lavapipe: prelude.h).
KDAR_FN vec3 trMarbleColor(uint i) {
    if (i == 3u) return vec3(0.5f, 0.5f, 0.5f);
    if (i == 4u) return vec3(0.6f, 0.59f, 0.58f);
    if (i == 7u) return vec3(0.2f, 0.2f, 0.33f);
    return vec3(0.58f, 0.58f, 0.6f);
}

// pbrt-v4's MarbleTexture's colour of m = p.y + variation·FBm(p) (p the
// scaled texture-space point): t = ½ + ½ sin m, then 1.5 × the cubic Bézier
// of the colours first … first + 3 at 6t − first (first = ⌊6t⌋ ≤ 5).
KDAR_FN PRECISE vec3 trMarbleColorAt(float m) {
    PRECISE float turns = m * 0.159154943091895f;  // 1/2π
    turns = abs(turns) < 8388608.0f ? turns - floor(turns) : 0.0f;
    PRECISE float t = 0.5f + 0.5f * trSinCosTurns(turns).x;
    PRECISE float ft = floor(t * 6.0f);
    uint first = uint(min(max(ft, 0.0f), 5.0f));
    PRECISE float u = t * 6.0f - float(first);
    PRECISE vec3 c01 = trMarbleColor(first) * (1.0f - u) + trMarbleColor(first + 1u) * u;
    PRECISE vec3 c12 = trMarbleColor(first + 1u) * (1.0f - u) + trMarbleColor(first + 2u) * u;
    PRECISE vec3 c23 = trMarbleColor(first + 2u) * (1.0f - u) + trMarbleColor(first + 3u) * u;
    PRECISE vec3 c012 = c01 * (1.0f - u) + c12 * u;
    PRECISE vec3 c123 = c12 * (1.0f - u) + c23 * u;
    return (c012 * (1.0f - u) + c123 * u) * 1.5f;
}

// pbrt's InsidePolkaDot: (s, t) is inside the dot of its unit cell (cells
// centred on integers), where a cell has a dot where N(cell + ½) > 0, of radius
// 0.35 about the cell centre shifted by up to 0.15 by two more noise values.
KDAR_FN bool trInsidePolkaDot(uint perm, float s, float t) {
    if (!(abs(s) < 1.0e30f) || !(abs(t) < 1.0e30f)) return false;
    PRECISE float sc = floor(s + 0.5f);
    PRECISE float tc = floor(t + 0.5f);
    // The three noise values through one call (the kernels inline each call).
    float n[3];
    KDAR_DONT_UNROLL for (uint i = 0u; i < 3u; i = i + 1u) {
        PRECISE vec3 at = i == 0u ? vec3(sc + 0.5f, tc + 0.5f, 0.5f)
                                  : (i == 1u ? vec3(sc + 1.5f, tc + 2.8f, 0.5f) : vec3(sc + 4.5f, tc + 9.8f, 0.5f));
        n[i] = trNoise(perm, at);
    }
    if (!(n[0] > 0.0f)) return false;
    PRECISE float radius = 0.35f;
    PRECISE float maxShift = 0.5f - radius;
    PRECISE float s0 = sc + maxShift * n[1];
    PRECISE float t0 = tc + maxShift * n[2];
    PRECISE float ds = s - s0;
    PRECISE float dt = t - t0;
    return ds * ds + dt * dt < radius * radius;
}

#endif
