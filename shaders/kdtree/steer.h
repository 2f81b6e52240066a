// steer.h — stage 2 steered by the neighbours (KD_FLAG_STEER; docs/sampler.md,
// "Steering"). Shared by GLSL and C++.
//
// Why: the error of a stratum seen by stage 1 rests on 0–1 samples (NI is 1 %
// of the budget), so darts placed by it follow noise (measured: sharper
// allocations raise the error). Here a subspace's budget is thrown in two
// generations over the same strata, the pixels of its sub-image (stratum r =
// pixel record r of the tree, its cell ∩ the core: no node per pixel):
//   * generation 1, half the budget, by volume alone;
//   * generation 2, the rest: a share a (--adaptivity) by the contrast
//     (max Y − min Y) / (|max Y| + |min Y|) of the generation-1 darts of the
//     stratum's 4 neighbouring pixels in its tree (12 below 8 spp: the 5 × 5
//     window's pixels of the other checkerboard colour), at most KD_STEER_CAP
//     times the stratum's volume share, the rest by volume; each colour of the
//     checkerboard gets its darts by volume and shares them among its strata;
//   * a stratum's darts are the first n1 + n2 points of one scrambled Sobol
//     sequence, and its estimate is their plain mean (vol / (n1 + n2) each).
// Unbiased: the darts a stratum gets depend on the other colour's values only,
// whose points are scrambled independently of its own, so its mean is
// unbiased given its count. Contrast is a ratio of exact min / max: the same
// bits for radiance × 2^k, and nothing to overflow over 1e-30 … 1e30.
//
// Invocation mapping: kdSteerError is one pixel record (kd_gen_error), reading
// the pixel records of its tree written by the generation-1 inserts and
// writing only its own error word; kdSteerVolume is one pixel record
// (kd_splat_pixels, splat.h kdSteerNormalise). Neither depends on scheduling.
#ifndef KDAR_KDTREE_STEER_H
#define KDAR_KDTREE_STEER_H
#include "accum.h"
#include "tree_split.h"

KDAR_FN bool kdSteered() { return (P.iq.w & KD_FLAG_STEER) != 0u; }

// No stratum's share of generation 2 exceeds KD_STEER_CAP times its volume's
// share (kdGenPlan; the shares are renormalised by the cumulative rounding).
// Why: a feature that generation 1 hit once (a strobe lit for 1/1000 of the
// shutter, a line 1/64 px wide) gave its 8 neighbours 256 darts each at 4 spp
// while the rest of the feature lost half its darts; with the cap at 6 the
// thin lines' error at 4 spp fell from 1.20 to 1.00 of random's and the
// strobe's at 16 spp by a quarter, with the edges unchanged (docs/sampler.md).
#define KD_STEER_CAP 6.0f

// Stratum r of tree t (0 .. pw·ph − 1, row by row over its sub-image): its image pixel.
KDAR_FN uvec2 kdSteerPixel(uint t, uint r) {
    uint tb = t * KD_TREE_U;
    uint pw = tree[tb + KT_PW];
    return uvec2(tree[tb + KT_PX0] + r % pw, tree[tb + KT_PY0] + r / pw);
}

// Extent [lo, hi) along d of pixel (px, py)'s cell ∩ the core of tree t: the
// stratum its darts lie in. The cell's planes are kdPixelPlane's, so a dart
// inside it has pixel (px, py) by kdPixelOf, the rule of its insert.
KDAR_FN void kdSteerBounds(uint t, uint px, uint py, uint d, OUT(float) lo, OUT(float) hi) {
    lo = treeF[t * KD_TREE_F + d];
    hi = treeF[t * KD_TREE_F + 8u + d];
    if (d < 2u) {
        uint k = d == 0u ? px : py;
        float res = float(d == 0u ? P.ir.x : P.ir.y);
        lo = max(lo, kdPixelPlane(k, res));
        hi = min(hi, kdPixelPlane(k + 1u, res));
    }
}

// Volume in pixel units of pixel (px, py)'s cell ∩ the core of tree t.
KDAR_FN PRECISE float kdSteerVolume(uint t, uint px, uint py) {
    PRECISE float v = 1.0f;
    for (uint d = 0u; d < P.ip.x; ++d) {
        float lo, hi;
        kdSteerBounds(t, px, py, d, lo, hi);
        v = kdPixelVolumeStep(v, d, lo, hi);
    }
    return v;
}

// log2 volume (scaled units) of the same box, KD_LOG2_ZERO when empty: the
// stratum's volume for kdGenPlan. Two parts, so that the plan takes the one
// every stratum of the tree shares once: x y (one log2 of the product), and
// the dimensions after them (the core's extents).
KDAR_FN PRECISE float kdSteerLog2VolXY(uint t, uint px, uint py) {
    float xlo, xhi, ylo, yhi;
    kdSteerBounds(t, px, py, 0u, xlo, xhi);
    kdSteerBounds(t, px, py, 1u, ylo, yhi);
    if (!(xlo < xhi) || !(ylo < yhi)) return KD_LOG2_ZERO;
    PRECISE float a = (xhi - xlo) * P.scale[0], b = (yhi - ylo) * P.scale[1];
    return kdLog2(a * b);
}

KDAR_FN PRECISE float kdSteerLog2VolOther(uint t) {
    PRECISE float s = 0.0f;
    for (uint d = 2u; d < P.ip.x; ++d) {
        float lo = treeF[t * KD_TREE_F + d], hi = treeF[t * KD_TREE_F + 8u + d];
        if (!(lo < hi)) return KD_LOG2_ZERO;
        s = s + kdLog2((hi - lo) * P.scale[d]);
    }
    return s;
}

// The two parts' sum (lother = kdSteerLog2VolOther(t)).
KDAR_FN PRECISE float kdSteerLog2VolWith(uint t, uint px, uint py, float lother) {
    PRECISE float xy = kdSteerLog2VolXY(t, px, py);
    return xy > KD_LOG2_ZERO && lother > KD_LOG2_ZERO ? xy + lother : KD_LOG2_ZERO;
}

KDAR_FN PRECISE float kdSteerLog2Vol(uint t, uint px, uint py) {
    return kdSteerLog2VolWith(t, px, py, kdSteerLog2VolOther(t));
}

// A pixel's colour on the image's checkerboard, (x + y) mod 2: its 4
// neighbours are of the other colour, and generation 2 plans each colour with
// a dart count of its own (generation.h kdGenPlan), so that no stratum's darts
// depend on any value of its colour, its own included.
KDAR_FN uint kdSteerColour(uvec2 p) { return (p.x + p.y) & 1u; }

// Pixel k (0..24, row by row) of the 5 x 5 window around a stratum's pixel:
// one of its 4 neighbours.
KDAR_FN bool kdSteerNear(uint k) { return k == 7u || k == 11u || k == 13u || k == 17u; }

// A finite dart of luminance y joins pixel record o (before its KD_ACC_DEN
// counts it): the record's least and largest luminance, which do not depend
// on the order the darts come in.
KDAR_FN void kdSteerRecord(uint o, float y) {
    bool first = simg[o + 2u * KD_ACC_DEN] == 0u;
    float lo = uintBitsToFloat(simg[o + KD_IMG_YMIN]), hi = uintBitsToFloat(simg[o + KD_IMG_YMAX]);
    simg[o + KD_IMG_YMIN] = floatBitsToUint(first ? y : min(lo, y));
    simg[o + KD_IMG_YMAX] = floatBitsToUint(first ? y : max(hi, y));
}

// Stratum r of tree t: log2 of the contrast of its neighbours' generation-1
// darts, its error for the plan of generation 2 before kdGenPlan adds its log2
// volume (and stores the sum back, for the error AOV: splat.h kdSplatPixel).
// Only pixels of the other colour are read: that keeps the estimate unbiased.
// Written to the pixel's own record (KD_IMG_STEER), which no other stratum
// reads or writes.
KDAR_FN void kdSteerError(uint t, uint r) {
    uint tb = t * KD_TREE_U;
    uint pw = tree[tb + KT_PW], ph = tree[tb + KT_PH];
    uint rx = r % pw, ry = r / pw;  // in the tree's sub-image
    // The pixels read: the 4 neighbours, or with fewer than 16 darts among them
    // (below 8 spp) also the 8 a knight's move away: the 5 x 5 window's pixels
    // of the other colour (odd k). The choice counts darts, not values: it does
    // not steer either. Over them, the least and largest luminance (a second
    // largest / least, robust to one outlier, was measured worse: it misses the
    // edges seen by few darts at 4 spp and the small light's single hits).
    uint seen = 0u;
    for (uint k = 0u; k < 25u; ++k) {
        uint qx = rx + k % 5u - 2u, qy = ry + k / 5u - 2u;  // wraps above pw, ph at the edges
        if (kdSteerNear(k) && qx < pw && qy < ph) seen = seen + sspp[tree[tb + KT_IMG_BASE] + qy * pw + qx];
    }
    bool wide = seen < 16u;
    float lo = 0.0f, hi = 0.0f;
    bool any = false;
    for (uint k = 0u; k < 25u; ++k) {
        uint qx = rx + k % 5u - 2u, qy = ry + k / 5u - 2u;
        if ((k & 1u) == 0u || !(wide || kdSteerNear(k)) || qx >= pw || qy >= ph) continue;
        uint o = (tree[tb + KT_IMG_BASE] + qy * pw + qx) * KD_IMG_WORDS;
        if (simg[o + 2u * KD_ACC_DEN] == 0u) continue;  // no finite dart there
        float a = uintBitsToFloat(simg[o + KD_IMG_YMIN]), b = uintBitsToFloat(simg[o + KD_IMG_YMAX]);
        lo = any ? min(lo, a) : a;
        hi = any ? max(hi, b) : b;
        any = true;
    }
    PRECISE float den = abs(hi) + abs(lo);
    PRECISE float c = any && den > 0.0f ? (hi - lo) / den : 0.0f;
    PRECISE float e = c > 0.0f ? kdLog2(c) : KD_LOG2_ZERO;
    simg[(tree[tb + KT_IMG_BASE] + r) * KD_IMG_WORDS + KD_IMG_STEER] = floatBitsToUint(e);
}

#endif
