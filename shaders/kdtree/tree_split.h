// tree_split.h — median split of a leaf along its longest scaled dimension, the
// anisotropic-vector update on splits, and the initial build of a tree (paper §4,
// §5, §5.3; DESIGN.md §3 stage 1.2 / stage 2.1, §4). Shared by GLSL and C++.
//
// Invocation mapping: called by the one invocation that owns tree t (kdBuild,
// kdInsert in insert.h); it writes only nodes/samples of tree t, and the order
// of its own steps is fixed, so results do not depend on scheduling.
#ifndef KDAR_KDTREE_TREE_SPLIT_H
#define KDAR_KDTREE_TREE_SPLIT_H

// Number of samples of leaf n whose coordinate d (as uint bits) is <= key.
KDAR_FN uint kdCountLE(uint n, uint d, uint key) {
    uint c = 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (floatBitsToUint(spos[s * KD_MAXD + d]) <= key) c = c + 1u;
        s = snext[s];
    }
    return c;
}

// The k-th smallest (0-based) coordinate d in leaf n, by bisection over the
// bit patterns (coordinates are >= 0, so uint order = float order): no local
// arrays, 30 passes over the list.
KDAR_FN float kdSelectCoord(uint n, uint d, uint k) {
    uint lo = 0u, hi = 0x3F800000u;
    while (lo < hi) {
        uint mid = lo + (hi - lo) / 2u;
        if (kdCountLE(n, d, mid) >= k + 1u) hi = mid;
        else lo = mid + 1u;
    }
    return uintBitsToFloat(lo);
}

KDAR_FN uint kdCountLess(uint n, uint d, float plane) {
    uint c = 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (spos[s * KD_MAXD + d] < plane) c = c + 1u;
        s = snext[s];
    }
    return c;
}

// Child c (side -1 left, +1 right of split dim d) of parent p: a = a_p + Δa,
// Δa = ±len·e_d pointing parent→child when the child's error density exceeds the
// parent's, child→parent otherwise, len = min(|ρ_c/ρ_p - 1|, a_max), ρ = ε / vol
// (densities, not ε: a child's ε is half its parent's in a flat region).
KDAR_FN void kdAniso(uint p, uint c, uint d, float side) {
    PRECISE float lc = nstat[c * 4u] - nstat[c * 4u + 2u], lp = nstat[p * 4u] - nstat[p * 4u + 2u];
    PRECISE float ratio = kdExp2(clamp(lc - lp, -30.0f, 30.0f));
    PRECISE float len = min(abs(ratio - 1.0f), P.fp.y);
    PRECISE float dir = lc > lp ? side : -side;
    for (uint i = 0u; i < KD_MAXD; ++i) naniso[c * KD_MAXD + i] = naniso[p * KD_MAXD + i];
    naniso[c * KD_MAXD + d] = naniso[p * KD_MAXD + d] + dir * len;
}

// Split leaf n of tree t at `plane` along `dim` (lo < plane < hi of the leaf):
// two children in the next node slots, the samples distributed (< plane: child
// 0), their statistics, errors (values of generations < KT_VIS) and anisotropy.
// False when the node capacity is spent.
KDAR_FN bool kdSplitAt(uint t, uint n, uint dim, float plane) {
    uint tb = t * KD_TREE_U;
    uint base = tree[tb + KT_NODE_BASE];
    if (tree[tb + KT_NODE_COUNT] + 2u > tree[tb + KT_NODE_CAP]) return false;
    uint c0 = base + tree[tb + KT_NODE_COUNT];
    uint c1 = c0 + 1u;
    tree[tb + KT_NODE_COUNT] = tree[tb + KT_NODE_COUNT] + 2u;
    for (uint d = 0u; d < KD_MAXD; ++d) {
        nlo[c0 * KD_MAXD + d] = nlo[n * KD_MAXD + d];
        nhi[c0 * KD_MAXD + d] = nhi[n * KD_MAXD + d];
        nlo[c1 * KD_MAXD + d] = nlo[n * KD_MAXD + d];
        nhi[c1 * KD_MAXD + d] = nhi[n * KD_MAXD + d];
    }
    nhi[c0 * KD_MAXD + dim] = plane;
    nlo[c1 * KD_MAXD + dim] = plane;
    nlink[c0 * 4u] = KD_NONE;
    nlink[c1 * 4u] = KD_NONE;
    nlink[c0 * 4u + 1u] = KD_NONE;
    nlink[c1 * 4u + 1u] = KD_NONE;
    nlink[c0 * 4u + 2u] = 0u;
    nlink[c1 * 4u + 2u] = 0u;
    nlink[c0 * 4u + 3u] = n;
    nlink[c1 * 4u + 3u] = n;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        uint next = snext[s];
        uint c = spos[s * KD_MAXD + dim] < plane ? c0 : c1;
        snext[s] = nlink[c * 4u + 1u];
        nlink[c * 4u + 1u] = s;
        nlink[c * 4u + 2u] = nlink[c * 4u + 2u] + 1u;
        s = next;
    }
    nlink[n * 4u] = c0;
    nlink[n * 4u + 1u] = KD_NONE;
    PRECISE float density = nstat[n * 4u] - nstat[n * 4u + 2u];
    nstat[c0 * 4u + 2u] = kdNodeLog2Vol(c0);
    nstat[c1 * 4u + 2u] = kdNodeLog2Vol(c1);
    nstat[c0 * 4u + 3u] = density;
    nstat[c1 * 4u + 3u] = density;
    nstat[c0 * 4u + 1u] = nstat[n * 4u + 1u];
    nstat[c1 * 4u + 1u] = nstat[n * 4u + 1u];
    // Stage 2 with one try: errors matter only to the next plan, which recomputes
    // them (generation.h), and the anisotropy only to Poisson tries (naniso holds
    // one record then): the children inherit the parent's error density.
    if (P.ir.w > 0u && P.iq.x == 1u) {
        nstat[c0 * 4u] = density + nstat[c0 * 4u + 2u];
        nstat[c1 * 4u] = density + nstat[c1 * 4u + 2u];
        return true;
    }
    uint vis = tree[tb + KT_VIS];
    kdLeafError(c0, vis);
    kdLeafError(c1, vis);
    if (P.iq.x > 1u) {  // the vectors exist for Poisson tries only
        kdAniso(n, c0, dim, -1.0f);
        kdAniso(n, c1, dim, 1.0f);
    }
    return true;
}

// Split leaf n of tree t when it holds more than P.ip.z samples. Dimensions are
// tried longest scaled extent first (ties: lower index); the plane lies between
// the two median coordinates, so both children are non-empty. Refused (false)
// when every dimension has coincident medians or the node capacity is spent.
KDAR_FN bool kdSplit(uint t, uint n) {
    uint cnt = nlink[n * 4u + 2u];
    if (cnt <= P.ip.z) return false;
    uint tb = t * KD_TREE_U;
    if (tree[tb + KT_NODE_COUNT] + 2u > tree[tb + KT_NODE_CAP]) return false;
    uint D = P.ip.x;
    uint tried = 0u;
    for (uint attempt = 0u; attempt < D; ++attempt) {
        uint best = KD_NONE;
        float bestExt = -1.0f;
        for (uint d = 0u; d < D; ++d) {
            if ((tried & (1u << d)) != 0u) continue;
            float ext = (nhi[n * KD_MAXD + d] - nlo[n * KD_MAXD + d]) * P.scale[d];
            if (ext > bestExt) {
                bestExt = ext;
                best = d;
            }
        }
        tried = tried | (1u << best);
        uint h = cnt / 2u;
        float a, b;
        uint left = 0u;
        if (cnt <= KD_LEAF_MAX) {  // the usual leaf (UΩ₂ + 1 samples): sort its coordinates once
            float c[KD_LEAF_MAX];
            uint m = 0u;
            uint s = nlink[n * 4u + 1u];
            while (s != KD_NONE && m < KD_LEAF_MAX) {
                float v = spos[s * KD_MAXD + best];
                uint q = m;
                while (q > 0u && v < c[q - 1u]) {
                    c[q] = c[q - 1u];
                    q = q - 1u;
                }
                c[q] = v;
                m = m + 1u;
                s = snext[s];
            }
            a = c[h - 1u];
            b = c[h];
            PRECISE float mid = 0.5f * (a + b);
            if (!(mid > a)) mid = b;
            while (left < cnt && c[left] < mid) left = left + 1u;
            if (left > 0u && left < cnt) return kdSplitAt(t, n, best, mid);
            continue;
        }
        a = kdSelectCoord(n, best, h - 1u);
        b = kdSelectCoord(n, best, h);
        PRECISE float m = 0.5f * (a + b);
        if (!(m > a)) m = b;
        left = kdCountLess(n, best, m);
        if (left > 0u && left < cnt) return kdSplitAt(t, n, best, m);
    }
    return false;
}

// The plane between pixel columns (or rows) k-1 and k of an axis of `res` pixels:
// the smallest float p with float(p · res) >= k, so that x < p exactly when the
// sample's pixel index uint(x · res) is below k (the rule of kdPixelX).
KDAR_FN float kdPixelPlane(uint k, float res) {
    float p = float(k) / res;
    // A few ulps at most: bounded. Each loop stops at its first step that
    // changes nothing (every later one would change nothing either).
    for (uint i = 0u; i < 4u; ++i) {
        float below = uintBitsToFloat(floatBitsToUint(p) - 1u);
        if (!(below * res >= float(k))) break;
        p = below;
    }
    for (uint i = 0u; i < 4u; ++i) {
        if (!(p * res < float(k))) break;
        p = uintBitsToFloat(floatBitsToUint(p) + 1u);
    }
    return p;
}

// Stage 2: split every leaf of tree t that spans more than one pixel in x or y at
// a pixel boundary (the middle one), so that every stratum lies in one pixel
// (generation.h). Runs on the root before the count splits, in node order; the
// children are split in turn. Leaves that cannot be split (node capacity) stay as they are.
KDAR_FN void kdPixelSplit(uint t) {
    uint tb = t * KD_TREE_U;
    uint base = tree[tb + KT_NODE_BASE];
    for (uint i = base; i < base + tree[tb + KT_NODE_COUNT]; ++i) {
        if (!kdIsLeaf(i)) continue;
        for (uint d = 0u; d < 2u; ++d) {
            float res = float(d == 0u ? P.ir.x : P.ir.y);
            uint first = uint(floor(nlo[i * KD_MAXD + d] * res)) + 1u;
            uint last = uint(ceil(nhi[i * KD_MAXD + d] * res)) - 1u;
            if (first > last) continue;  // within one pixel along d
            float plane = kdPixelPlane(first + (last - first) / 2u, res);
            if (plane > nlo[i * KD_MAXD + d] && plane < nhi[i * KD_MAXD + d] && kdSplitAt(t, i, d, plane)) break;
        }
    }
}

// Initial build of tree t: its root (node base, box set, all initial samples
// linked) is cut at pixel boundaries in unsteered stage 2 (kdPixelSplit), then split
// breadth-first in node order until no leaf exceeds P.ip.z. Then
// stage 1 builds its heap (kdBuildHeap), stage 2 plans generation 1 (generation.h).
KDAR_FN void kdBuild(uint t) {
    uint tb = t * KD_TREE_U;
    uint base = tree[tb + KT_NODE_BASE];
    // Root: box already written (nlo/nhi of node base); samples linked in index order.
    nlink[base * 4u] = KD_NONE;
    nlink[base * 4u + 1u] = KD_NONE;
    nlink[base * 4u + 2u] = 0u;
    nlink[base * 4u + 3u] = KD_NONE;
    if (P.iq.x > 1u)  // anisotropic vectors exist for Poisson tries only (kd_wave.cpp)
        for (uint d = 0u; d < KD_MAXD; ++d) naniso[base * KD_MAXD + d] = 0.0f;
    tree[tb + KT_NODE_COUNT] = 1u;
    uint sb = tree[tb + KT_SAMPLE_BASE];
    for (uint s = sb; s < sb + tree[tb + KT_SAMPLE_COUNT]; ++s) kdLinkSample(base, s);
    nstat[base * 4u + 2u] = kdNodeLog2Vol(base);
    nstat[base * 4u + 3u] = 0.0f;
    nstat[base * 4u + 1u] = 0.0f;
    kdLeafError(base, tree[tb + KT_VIS]);
    // Stage 2, the pixel grid first: strata are whole pixels. Steered (steer.h),
    // the strata are the pixels themselves, not nodes: the tree holds only the
    // stage-1 samples, split by count, for the splat's fallback cells.
    if (P.ir.w > 0u && (P.iq.w & KD_FLAG_STEER) == 0u) kdPixelSplit(t);
    for (uint i = base; i < base + tree[tb + KT_NODE_COUNT]; ++i)
        if (kdIsLeaf(i)) kdSplit(t, i);
    tree[tb + KT_HEAP_COUNT] = 0u;
}

#endif
