// sobol.h — the Sobol sequence in up to 7 dimensions and its Owen scrambling,
// for the sobol baseline sampler (the sampler a pbrt-v4 or Cycles user starts
// from). The points and the scramble are shaders/lds.h's, the kd-tree darts'
// too; this header derives the direction numbers once more from the primitive
// polynomials (kDirections), which tests/baseline_samplers_test.cpp checks
// shaders/lds.h's kdSobolDirection (through sample) against.
//
// Generator matrices: Joe & Kuo's direction numbers ("Constructing Sobol
// sequences with better two-dimensional projections", SIAM J. Sci. Comput.
// 2008; the new-joe-kuo-6.21201 table), dimension 0 being van der Corput.
// Points are in natural (not Gray-code) order: sample i is the XOR of the
// direction numbers of the set bits of i, so the first 2^m points of every
// dimension fall one in each interval of width 2^-m, and dimensions 0 and 1
// form a (0, m, 2)-net. The scramble is described in shaders/lds.h.
#pragma once

#include <array>
#include <cstdint>

#include "cpu_reference/kdtree/sobol_table.h"
#include "sampler/sampler_rng.h"

namespace kdar::sobol {

constexpr int kDims = 7;

namespace detail {

struct Primitive {
    uint32_t s, a;       // degree and coefficients of the primitive polynomial
    uint32_t m[4];       // initial direction integers m_1..m_s (odd, m_k < 2^k)
};

// Joe–Kuo dimensions 2..7 (their dimension 1 is van der Corput).
constexpr Primitive kJoeKuo[kDims - 1] = {
    {1, 0, {1, 0, 0, 0}}, {2, 1, {1, 3, 0, 0}},  {3, 1, {1, 3, 1, 0}},
    {3, 2, {1, 1, 1, 0}}, {4, 1, {1, 1, 3, 3}}, {4, 4, {1, 3, 5, 13}},
};

constexpr std::array<std::array<uint32_t, 32>, kDims> directionNumbers() {
    std::array<std::array<uint32_t, 32>, kDims> v{};
    for (int k = 0; k < 32; ++k) v[0][k] = uint32_t(1) << (31 - k);
    for (int d = 1; d < kDims; ++d) {
        const Primitive& p = kJoeKuo[d - 1];
        for (uint32_t k = 0; k < 32; ++k) {
            if (k < p.s) {
                v[d][k] = p.m[k] << (31 - k);
            } else {
                uint32_t x = v[d][k - p.s] ^ (v[d][k - p.s] >> p.s);
                for (uint32_t i = 1; i < p.s; ++i)
                    if ((p.a >> (p.s - 1 - i)) & 1u) x ^= v[d][k - i];
                v[d][k] = x;
            }
        }
    }
    return v;
}

}  // namespace detail

inline constexpr std::array<std::array<uint32_t, 32>, kDims> kDirections = detail::directionNumbers();

// Coordinate `dim` of point `index`, as 32 fraction bits: the XOR of the
// direction numbers of its set bits, from the table the kd-tree's darts read
// too (cpu_reference/kdtree/sobol_table.h, built from shaders/lds.h).
inline uint32_t sample(uint32_t index, int dim) {
    const uint32_t* v = kd::sobolDirections() + 32 * dim;
    uint32_t x = 0;
    for (int k = 0; index != 0; ++k, index >>= 1) x ^= v[k] & (0u - (index & 1u));  // dart.h kdSobolPoint: no branch
    return x;
}

inline uint32_t reverseBits(uint32_t v) { return shader::kdReverseBits(v); }

// A nested uniform-like scramble of the 32 fraction bits v, keyed by seed (shaders/lds.h).
inline uint32_t owenScramble(uint32_t v, uint32_t seed) { return shader::kdOwenScramble(v, seed); }

}  // namespace kdar::sobol
