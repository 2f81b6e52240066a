// stratified.h — the pieces of the stratified sampler that tests check alone:
// the cell layout, the hash permutation and the jittered coordinate.
#pragma once

#include <cstdint>

#include "sampler/pixel_sampler.h"

namespace kdar::stratified {

// Columns of the nx × ny = n layout of a 2-D group: the largest divisor of n
// not above √n (n = 12 → 3 × 4, n = 16 → 4 × 4, n = 7 → 1 × 7).
constexpr uint32_t columnsFor(uint32_t n) {
    uint32_t best = 1;
    for (uint32_t c = 1; uint64_t(c) * c <= n; ++c)
        if (n % c == 0) best = c;
    return best;
}

// Element i of a pseudo-random permutation of 0..n-1 keyed by p (Kensler,
// "Correlated Multi-Jittered Sampling", Pixar 2013; pbrt-v4's
// PermutationElement): a bijection for every key, by cycle-walking a hash
// that is a bijection on the next power of two.
constexpr uint32_t permute(uint32_t i, uint32_t n, uint32_t p) {
    uint32_t w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= n);
    return (i + p) % n;
}

// The coordinate jittered by r ∈ [0, 1) inside cell `cell` of `cells` equal
// intervals of [0, 1), computed in double (exact for cells < 2^29) and kept
// below 1 where the float rounds up.
inline float inCell(uint32_t cell, float r, uint32_t cells) {
    const float v = float((double(cell) + double(r)) / double(cells));
    return v < 1.0f ? v : kBelowOne;
}

}  // namespace kdar::stratified
