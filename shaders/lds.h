// lds.h — the Sobol sequence in up to 7 dimensions and its Owen scrambling,
// shared by GLSL and C++ (DESIGN.md §5: integer operations only, so every
// device gives the same points). Used by the kd-tree's stage-2 darts
// (dart.h: a stratum's n darts are its n first scrambled points) and, through
// host/sampler/sobol.h, by the sobol and mitchell baseline samplers.
//
// Generator matrices: Joe & Kuo's direction numbers ("Constructing Sobol
// sequences with better two-dimensional projections", SIAM J. Sci. Comput.
// 2008; the new-joe-kuo-6.21201 table), dimension 0 being van der Corput.
// host/sampler/sobol.h derives them again from the primitive polynomials, and
// a test checks kdSobolDirection against them. Points are in natural (not
// Gray-code) order: sample i is the XOR of the direction numbers of the set
// bits of i, so the first 2^m points of every dimension fall one in each
// interval of width 2^-m, and dimensions 0 and 1 form a (0, m, 2)-net.
//
// Scrambling: pbrt-v4's FastOwenScrambler (after Vegdahl's hash on the
// bit-reversed value): every operation carries information only from more
// significant digits to less significant ones, so it is a nested (Owen-type)
// scramble and keeps the net and stratification properties above, and each
// scrambled point is uniform on [0, 1).
#ifndef KDAR_LDS_H
#define KDAR_LDS_H
#include "prelude.h"

#define KD_SOBOL_DIMS 7u


// Joe–Kuo's primitive polynomials for dimensions 1..6, one word each: degree s
// (bits 0–2), coefficients a (bits 3–6), initial direction integers m_1..m_s
// (4 bits each from bit 7). host/sampler/sobol.h derives the same direction
// numbers with its own loop, and tests/baseline_samplers_test.cpp checks that
// the points of the table built from kdSobolDirection are each of them.
KDAR_FN uint kdSobolPrimitive(uint dim) {
    return dim == 1u ? 0x81u
         : dim == 2u ? 0x188Au
         : dim == 3u ? 0x988Bu
         : dim == 4u ? 0x8893u
         : dim == 5u ? 0x19888Cu
                     : 0x6A98A4u;
}

// Direction number v_k (k < 32) of dimension `dim` (< 7), as 32 fraction bits,
// by the recurrence v_k = v_{k−s} ^ (v_{k−s} >> s) ^ the a-selected v_{k−i}
// (van der Corput for dimension 0). Point `index` of a dimension is the XOR of
// the v_k of the set bits k of index. Nothing evaluates this per point: the
// kernels read the 7 × 32 numbers from a table filled once from it
// (kdtree_abi.h KD_B_SOBOL, cpu_reference/kdtree/sobol_table.h; the host's
// sobol sampler reads the same table), since the recurrence per point cost
// half of a dart's throw. A table in the shader itself (a dynamically indexed
// constant array) cost lavapipe 6x the whole throw kernel (docs/vulkan.md).
KDAR_FN uint kdSobolDirection(uint dim, uint kOut) {
    uint code = kdSobolPrimitive(dim);
    uint s = code & 7u, a = (code >> 3u) & 15u;
    uint w1 = 0u, w2 = 0u, w3 = 0u, w4 = 0u;  // v_{k-1} .. v_{k-4}
    uint v = 0u;
    for (uint k = 0u; k <= kOut && k < 32u; ++k) {
        if (dim == 0u) {
            v = 0x80000000u >> k;  // van der Corput
        } else if (k < s) {
            v = ((code >> (7u + 4u * k)) & 15u) << (31u - k);
        } else {
            uint vs = s == 1u ? w1 : (s == 2u ? w2 : (s == 3u ? w3 : w4));
            v = vs ^ (vs >> s);
            if (s > 1u && ((a >> (s - 2u)) & 1u) != 0u) v = v ^ w1;
            if (s > 2u && ((a >> (s - 3u)) & 1u) != 0u) v = v ^ w2;
            if (s > 3u && ((a >> (s - 4u)) & 1u) != 0u) v = v ^ w3;
        }
        w4 = w3;
        w3 = w2;
        w2 = w1;
        w1 = v;
    }
    return v;
}

KDAR_FN uint kdReverseBits(uint v) {
    v = ((v >> 1u) & 0x55555555u) | ((v & 0x55555555u) << 1u);
    v = ((v >> 2u) & 0x33333333u) | ((v & 0x33333333u) << 2u);
    v = ((v >> 4u) & 0x0F0F0F0Fu) | ((v & 0x0F0F0F0Fu) << 4u);
    v = ((v >> 8u) & 0x00FF00FFu) | ((v & 0x00FF00FFu) << 8u);
    return (v >> 16u) | (v << 16u);
}

// A nested uniform-like scramble of the 32 fraction bits v, keyed by seed.
KDAR_FN uint kdOwenScramble(uint v, uint seed) {
    v = kdReverseBits(v);
    v = v ^ (v * 0x3d20adeau);
    v = v + seed;
    v = v * ((seed >> 16u) | 1u);
    v = v ^ (v * 0x05526c56u);
    v = v ^ (v * 0x53a22864u);
    return kdReverseBits(v);
}

#endif
