// generation.h — stage 2 as generations of stratified darts, the weights that
// keep adaptive sampling unbiased (DESIGN.md §3–§4; docs/sampler.md,
// "Generations"). Shared by GLSL and C++.
//
// Why: when a sample's value steers darts towards itself (the paper's loop: the
// leaf of largest error gets the next dart, its error recomputed at once), the
// leaves whose samples happened to miss a feature stop being refined while their
// samples keep standing for them, and a hit's own weight shrinks with the
// refinement it caused: a line 1/64 px wide lost 90 % of its energy, edges kept a
// bias that more samples did not remove. Here a subspace's Bi darts are thrown
// in generations g = 1..G (doubling sizes, Bi/2^(G-1) .. Bi/2), and:
//   * a generation is planned before any of its darts is thrown: its strata are
//     the tree's leaves (each inside one pixel: kdPixelSplit; steered, the
//     pixels of the tree's sub-image themselves, steer.h), each stratum gets
//     n >= 1 darts, the rest in proportion to its error (Eq. 5–8 over the values
//     of earlier generations only: kdVisible), by cumulative rounding;
//   * a dart is uniform in its stratum ∩ core (Poisson-spaced against its own
//     generation only), so nothing about where a generation's samples go depends
//     on their own values;
//   * a sample weighs c_g · vol(stratum)/n, c_g = (darts of its generation)/Bi:
//     each generation is a stratified estimate of every pixel, and the mixture
//     with fixed shares c_g is one too (splat.h).
// Stage-1 samples steer (error metric, borrowed across borders) but are not
// reconstructed. Splits inside a generation (more than UΩ₂ samples in a leaf)
// refine the strata of the next one.
//
// The pass that opens generation g (after the build, and after each generation),
// each step over every tree of the wave:
//   kdGenLeafError(t, n)  one node: a leaf's error with generations < g visible;
//                         writes only its node (steered: kdGenPixelError, one
//                         pixel record, writes only its error word);
//   kdGenPlan(t)          one tree: the strata, their darts, the generation's size.
// No result depends on scheduling.
#ifndef KDAR_KDTREE_GENERATION_H
#define KDAR_KDTREE_GENERATION_H
#include "steer.h"

// log2 volume (scaled units) of leaf n ∩ the core of tree t; KD_LOG2_ZERO when empty.
KDAR_FN PRECISE float kdCoreLog2Vol(uint t, uint n) {
    PRECISE float s = 0.0f;
    for (uint d = 0u; d < P.ip.x; ++d) {
        float lo = max(nlo[n * KD_MAXD + d], treeF[t * KD_TREE_F + d]);
        float hi = min(nhi[n * KD_MAXD + d], treeF[t * KD_TREE_F + 8u + d]);
        if (!(lo < hi)) return KD_LOG2_ZERO;
        s = s + kdLog2((hi - lo) * P.scale[d]);
    }
    return s;
}

// Volume in pixel units (x, y in pixels, other dimensions in [0,1)) of leaf n ∩ core.
KDAR_FN PRECISE float kdCorePixelVolume(uint t, uint n) {
    PRECISE float v = 1.0f;
    for (uint d = 0u; d < P.ip.x; ++d) {
        float lo = max(nlo[n * KD_MAXD + d], treeF[t * KD_TREE_F + d]);
        float hi = min(nhi[n * KD_MAXD + d], treeF[t * KD_TREE_F + 8u + d]);
        v = kdPixelVolumeStep(v, d, lo, hi);
    }
    return v;
}

// Step 1, node n of tree t: a leaf's error with the generations before KT_GEN + 1
// visible (the pass runs before kdGenPlan advances the generation).
KDAR_FN bool kdTreeDone(uint t) { return tree[t * KD_TREE_U + KT_OWN_DONE] >= tree[t * KD_TREE_U + KT_BUDGET]; }

KDAR_FN void kdGenLeafError(uint t, uint n) {
    if (!kdIsLeaf(n) || kdTreeDone(t)) return;
    kdLeafError(n, tree[t * KD_TREE_U + KT_GEN] + 1u);
}

// Steered (steer.h), stratum r of tree t (its pixel record IMG_BASE + r):
// generation 1 goes by volume alone (kdGenPlan gives the error no share: none
// to compute), generation 2 by the neighbours' contrast.
KDAR_FN void kdGenPixelError(uint t, uint r) {
    if (kdTreeDone(t) || tree[t * KD_TREE_U + KT_GEN] != 1u) return;
    kdSteerError(t, r);
}

// Where tree t's plan starts in nplan (and its scratch in heapKey, heapNode): a stratum
// per leaf at the tree's node base, a stratum per pixel (steered) at its
// pixel records' base. Wave::allocate sizes both arrays for either.
KDAR_FN uint kdPlanBase(uint t) {
    return tree[t * KD_TREE_U + (kdSteered() ? KT_IMG_BASE : KT_NODE_BASE)];
}

// Darts of generation g (of G) for a tree with B darts, `done` of them thrown, and
// L strata: the cumulative target B / 2^(G-g), at least one per stratum, and the
// whole rest when the next generation could not give every stratum two.
KDAR_FN uint kdGenSize(uint B, uint done, uint g, uint G, uint L) {
    uint rest = B > done ? B - done : 0u;
    uint target = g >= G ? B : (B >> (G - g));
    uint n = target > done ? target - done : 0u;
    if (n < L) n = L;
    if (n >= rest || rest - n < 2u * L) n = rest;
    return n;
}

// Steered (steer.h): generation 1 takes half of the B darts, at least one per
// stratum (all of them when B is below the strata), generation 2 the rest.
KDAR_FN uint kdSteerGenSize(uint B, uint done, uint g, uint L) {
    uint rest = B > done ? B - done : 0u;
    if (g >= 2u) return rest;
    return min(rest, max(B >> 1u, L));
}

// Bits 0, 2, 4, ... of v, packed (the x half of a Morton code).
KDAR_FN uint kdCompact1By1(uint v) {
    v = v & 0x55555555u;
    v = (v ^ (v >> 1u)) & 0x33333333u;
    v = (v ^ (v >> 2u)) & 0x0F0F0F0Fu;
    v = (v ^ (v >> 4u)) & 0x00FF00FFu;
    v = (v ^ (v >> 8u)) & 0x0000FFFFu;
    return v;
}

// Pixel (x, y) of Morton index m over a 2^bx × 2^by grid: the low 2·min(bx, by)
// bits interleaved (x in the even ones), the rest the longer axis' high bits.
KDAR_FN uvec2 kdMortonPixel(uint m, uint bx, uint by) {
    uint b = min(bx, by);
    uint low = b >= 16u ? m : m & ((1u << (2u * b)) - 1u);
    uint high = b >= 16u ? 0u : m >> (2u * b);
    uint x = kdCompact1By1(low), y = kdCompact1By1(low >> 1u);
    if (bx > by) x = x | (high << b);
    else y = y | (high << b);
    return uvec2(x, y);
}

// Step 2, tree t: opens the next generation. Strata: the leaves that meet the
// core, in node order (nplan[2i] = node; steered, the pixels whose cells meet
// it, in Morton order, nplan[2i] = pixel record). Each gets one dart, the rest go in
// proportion to ε · vol(leaf ∩ core) / vol(leaf) by cumulative rounding (no sort,
// the total is exact; nplan[2i+1] = end of stratum i's darts). With fewer darts
// than strata (a budget too small to cover its pixels) the first strata get none
// of the +1 and the rounding alone decides.
#define KD_PLAN_COLOUR1 0x80000000u  // kdGenPlan's scratch: the stratum is of colour 1 (node and pixel record ids are below 2^31)

KDAR_FN void kdGenPlan(uint t) {
    if (kdTreeDone(t)) return;  // its budget is spent: nothing changes (extra passes are no-ops)
    uint tb = t * KD_TREE_U;
    uint base = kdPlanBase(t);
    uint g = tree[tb + KT_GEN] + 1u;
    tree[tb + KT_GEN] = g;
    tree[tb + KT_VIS] = g;
    // Strata and the largest log2 share (shares are taken relative to it: no overflow).
    uint L = 0u;
    // lmax per colour (steered generation 2, below): a colour's shares must not
    // move with the other colour's errors, not even by a rounding.
    PRECISE float lmax = KD_LOG2_ZERO, lmax1 = KD_LOG2_ZERO, vmax = KD_LOG2_ZERO;
    // Steered (steer.h): the strata are the tree's pixels, generation 1 by
    // volume alone, generation 2 by the error kdSteerError left in each pixel's
    // record; each stratum continues its Sobol sequence after generation 1's
    // darts (insert.h kdSelect).
    bool steered = kdSteered();
    uint count = tree[tb + KT_NODE_COUNT];
    PRECISE float lother = steered ? kdSteerLog2VolOther(t) : 0.0f;
    // Steered, the pixels in Morton order (kdMortonPixel), so that the
    // cumulative rounding below spreads its remainders over the image in 2D
    // (in rows, a budget short of 2 darts a pixel left whole columns with 1).
    uint bx = 0u, by = 0u;
    if (steered) {
        while ((1u << bx) < tree[tb + KT_PW]) bx = bx + 1u;
        while ((1u << by) < tree[tb + KT_PH]) by = by + 1u;
        count = 1u << (bx + by);
    }
    for (uint m = 0u; m < count; ++m) {
        uint r = m;
        uvec2 p = uvec2(0u);  // steered: the image pixel of stratum r
        if (steered) {
            uvec2 q = kdMortonPixel(m, bx, by);  // in the sub-image
            if (q.x >= tree[tb + KT_PW] || q.y >= tree[tb + KT_PH]) continue;
            r = q.y * tree[tb + KT_PW] + q.x;
            p = uvec2(tree[tb + KT_PX0] + q.x, tree[tb + KT_PY0] + q.y);
        }
        uint i = base + r;  // the node, or the pixel record
        PRECISE float lc, l;
        bool c1 = false;
        if (steered) {
            lc = kdSteerLog2VolWith(t, p.x, p.y, lother);
            l = 0.0f;
            if (g == 2u && lc > KD_LOG2_ZERO) {  // contrast (steer.h kdSteerError) × volume
                PRECISE float c = uintBitsToFloat(simg[i * KD_IMG_WORDS + KD_IMG_STEER]);
                l = c > KD_LOG2_ZERO ? c + lc : KD_LOG2_ZERO;
                simg[i * KD_IMG_WORDS + KD_IMG_STEER] = floatBitsToUint(l);  // the pixel's error AOV
            }
            // The colour (generation 2) rides in bit 31 of the stratum's id until
            // the last loop: computed once per stratum.
            c1 = g == 2u && kdSteerColour(p) == 1u;
        } else {
            if (!kdIsLeaf(i)) continue;
            lc = kdCoreLog2Vol(t, i);
            l = nstat[i * 4u] - nstat[i * 4u + 2u] + lc;
        }
        if (!(lc > KD_LOG2_ZERO)) continue;
        nplan[(base + L) * 2u] = i | (c1 ? KD_PLAN_COLOUR1 : 0u);
        nplan[(base + L) * 2u + 1u] = floatBitsToUint(l);  // the error share, until the second loop
        heapKey[base + L] = lc;                              // scratch: stage 2 has no heap
        if (c1) lmax1 = max(lmax1, l);
        else lmax = max(lmax, l);
        vmax = max(vmax, lc);
        L = L + 1u;
    }
    // Defensive mixture (docs/sampler.md, "Generations"): a share P.fq.w of the
    // darts follows the error, the rest the volume, so no stratum is sampled less
    // than (1 - a) times its volume's share and no weight exceeds 1/(1 - a) times
    // the uniform one. A steered generation 2 plans its two pixel colours apart
    // (steer.h kdSteerColour): each colour's darts are fixed by volumes alone and
    // shared by its own strata, whose errors read only the other colour.
    bool colours = steered && g == 2u;
    PRECISE float se0 = 0.0f, se1 = 0.0f, sv0 = 0.0f, sv1 = 0.0f;
    uint L0 = 0u;
    for (uint k = 0u; k < L; ++k) {
        bool c1 = (nplan[(base + k) * 2u] & KD_PLAN_COLOUR1) != 0u;
        PRECISE float e = kdExp2(max(uintBitsToFloat(nplan[(base + k) * 2u + 1u]) - (c1 ? lmax1 : lmax), -120.0f));
        PRECISE float v = kdExp2(max(heapKey[base + k] - vmax, -120.0f));
        nplan[(base + k) * 2u + 1u] = floatBitsToUint(e);  // the next loop divides them by the sums
        heapKey[base + k] = v;
        if (c1) {
            se1 = se1 + e;
            sv1 = sv1 + v;
        } else {
            se0 = se0 + e;
            sv0 = sv0 + v;
            L0 = L0 + 1u;
        }
    }
    PRECISE float total0 = 0.0f, total1 = 0.0f;
    PRECISE float a = steered && g == 1u ? 0.0f : P.fq.w;
    for (uint k = 0u; k < L; ++k) {
        bool c1 = (nplan[(base + k) * 2u] & KD_PLAN_COLOUR1) != 0u;
        PRECISE float e = uintBitsToFloat(nplan[(base + k) * 2u + 1u]) / (c1 ? se1 : se0);
        PRECISE float v = heapKey[base + k] / (c1 ? sv1 : sv0);
        // Steered generation 2: heapNode keeps the darts the stratum had in
        // generation 1, which its pixel counted (they all lie in its cell, steer.h
        // kdSteerBounds), for kdSelect: its darts continue the stratum's Sobol
        // sequence after them (the count goes on growing during generation 2).
        if (colours) heapNode[base + k] = sspp[nplan[(base + k) * 2u] & ~KD_PLAN_COLOUR1];
        PRECISE float sh = a * e + (1.0f - a) * v;
        if (colours) sh = min(sh, KD_STEER_CAP * v);  // steer.h: a rare hit does not take it all
        nplan[(base + k) * 2u + 1u] = floatBitsToUint(sh);
        if (c1) total1 = total1 + sh;
        else total0 = total0 + sh;
    }
    uint done = tree[tb + KT_OWN_DONE];
    uint N = steered ? kdSteerGenSize(tree[tb + KT_BUDGET], done, g, L) : kdGenSize(tree[tb + KT_BUDGET], done, g, P.ir.w, L);
    // One dart per stratum first, but in a steered generation 2 (its shares
    // already give every stratum at least (1 - a) of its volume's darts).
    uint one = N >= L && !colours ? 1u : 0u;
    uint holes = 0u;
    uint M = N - one * L;  // darts given by the shares
    // Colour 1's darts by its volume (no colour 1 when not steered).
    PRECISE float m1 = (sv1 / (sv0 + sv1)) * float(M) + 0.5f;  // PRECISE: no fused multiply-add on either side
    uint M1 = colours && L0 < L ? min(M, uint(floor(m1))) : 0u;
    if (L0 == 0u) M1 = M;
    uint M0 = M - M1;
    // The cumulative rounding starts at a random offset per tree, generation and
    // colour (keyed by them, never by a value: unbiased as before), so that no
    // fixed pattern of the remainders lines up with the image over the seeds.
    // Steered or not: the unsteered generations round the same way.
    float off0 = rngFloat(P.ip.y, tree[tb + KT_SUBSPACE], g, RNG_PLAN);
    float off1 = rngFloat(P.ip.y, tree[tb + KT_SUBSPACE], g, RNG_PLAN + 1u);
    PRECISE float cum0 = 0.0f, cum1 = 0.0f;
    uint prev0 = 0u, prev1 = 0u, seen0 = 0u, seen1 = 0u, end = 0u;
    for (uint k = 0u; k < L; ++k) {
        bool c1 = (nplan[(base + k) * 2u] & KD_PLAN_COLOUR1) != 0u;
        nplan[(base + k) * 2u] = nplan[(base + k) * 2u] & ~KD_PLAN_COLOUR1;  // the id alone, for kdSelect
        PRECISE float sh = uintBitsToFloat(nplan[(base + k) * 2u + 1u]);
        uint C, prevC;
        if (c1) {
            cum1 = cum1 + sh;
            seen1 = seen1 + 1u;
            PRECISE float x = (cum1 / total1) * float(M1) + off1;
            C = seen1 == L - L0 ? M1 : min(M1, uint(floor(x)));
            prevC = prev1;
        } else {
            cum0 = cum0 + sh;
            seen0 = seen0 + 1u;
            PRECISE float x = (cum0 / total0) * float(M0) + off0;
            C = seen0 == L0 ? M0 : min(M0, uint(floor(x)));
            prevC = prev0;
        }
        if (C < prevC) C = prevC;
        end = end + one + (C - prevC);
        if (one + (C - prevC) == 0u && !colours) holes = holes + 1u;  // steered: it has generation 1's darts
        if (c1) prev1 = C;
        else prev0 = C;
        nplan[(base + k) * 2u + 1u] = end;
    }
    tree[tb + KT_PLAN_COUNT] = L;
    tree[tb + KT_PLAN_NEXT] = 0u;
    tree[tb + KT_GEN_SIZE] = N;
    tree[tb + KT_GEN_END] = done + N;
    tree[tb + KT_HOLES] = tree[tb + KT_HOLES] + holes;
}

// The stratum of dart q (0-based in the generation) of tree t: binary search over
// the strata's ends. Returns the index into the tree's plan.
KDAR_FN uint kdStratumOf(uint t, uint q) {
    uint base = kdPlanBase(t);
    uint lo = 0u, hi = tree[t * KD_TREE_U + KT_PLAN_COUNT];
    while (lo < hi) {
        uint mid = lo + (hi - lo) / 2u;
        if (nplan[(base + mid) * 2u + 1u] <= q) lo = mid + 1u;
        else hi = mid;
    }
    return lo;
}

// Darts planned for stratum k of tree t.
KDAR_FN uint kdStratumDarts(uint t, uint k) {
    uint base = kdPlanBase(t);
    uint end = nplan[(base + k) * 2u + 1u];
    return k == 0u ? end : end - nplan[(base + k - 1u) * 2u + 1u];
}

#endif
