// splat.h — final split to one sample per cell and splatting of Eq. 10 into a
// per-subspace sub-image (paper §6, §6.2; DESIGN.md reconstruction 1–3).
// Shared by GLSL and C++.
//
// Three steps, each with bounded work per invocation (lavapipe ends an
// invocation after 65535 loop iterations, VULKAN-FACTS; a tree can hold 10^5
// samples): kdSplatSample (one sample: spp, outlier counts, largest |value|),
// kdSplatLeafCount (one leaf: its survivors, added to itself and its ancestors),
// kdSplatNode (one node: the root fixes the exponent and splats an empty tree;
// a leaf with survivors final-splits and splats its cells). They write only tree
// t's sub-image (simg/sspp at its KT_IMG_BASE), survivor counts (heapNode) and
// descriptor, through ATOMIC_ADD/ATOMIC_MAX on integers: exact and commutative,
// so any order gives the same bits. kdSplatTree runs the steps in order on the
// CPU; the host gathers sub-images in subspace order.
//
// Survivors: own samples with a value and no removal verdict. Cells: a node's
// subtree without survivors is merged into its sibling, i.e. a leaf's cell is
// the core box cut only by the split planes of ancestors whose other child has
// survivors; inside a leaf the cell is median-split (longest scaled dimension
// first, plane midway between the two median samples) until each cell holds one
// survivor. So the cells of all subspaces tile [0,1)^D. Positions only: each cell
// keeps its leaf's error. A tree without survivors splats its core with value 0.
// Fixed point: value v → round(v · 2^e), e per sub-image from its largest |v|
// (|v·2^e| < 2^24); weight w = (overlap_x · overlap_y in pixels) · (volume in the
// other dims) → round(w · 2^28). Per pixel: Σ v_i·W_i (r, g, b), Σ W_i, Σ err_i·W_i.
#ifndef KDAR_KDTREE_SPLAT_H
#define KDAR_KDTREE_SPLAT_H

KDAR_FN bool kdSurvives(uint s) {
    return (sflag[s] & (KD_S_OWN | KD_S_EVAL)) == (KD_S_OWN | KD_S_EVAL) && sout[s] == 0u;
}

KDAR_FN void kdSplatCell(uint t, uint s, vec4 lo0, vec4 lo1, vec4 hi0, vec4 hi1, float err,
                         bool hasValue, int vexp) {
    uint tb = t * KD_TREE_U;
    PRECISE float vol = 1.0f;
    for (uint d = 2u; d < P.ip.x; ++d) {
        vol = vol * (kdGet(hi0, hi1, d) - kdGet(lo0, lo1, d));
        if (vol < 7.88860905e-31f) vol = 0.0f;  // 2^-100: explicit flush, no denormals
    }
    if (!(vol > 0.0f)) return;
    float W = float(P.ir.x), H = float(P.ir.y);
    PRECISE float x0 = lo0.x * W, x1 = hi0.x * W, y0 = lo0.y * H, y1 = hi0.y * H;
    float scale = uintBitsToFloat(uint(vexp + 127) << 23u);
    int64_t v0 = 0, v1 = 0, v2 = 0;
    if (hasValue) {
        v0 = int64_t(floor(sval[s * 4u] * scale + 0.5f));
        v1 = int64_t(floor(sval[s * 4u + 1u] * scale + 0.5f));
        v2 = int64_t(floor(sval[s * 4u + 2u] * scale + 0.5f));
    }
    int64_t eq = int64_t(floor(clamp(err, -4096.0f, 4096.0f) * KD_ERR_SCALE + 0.5f));
    int px0 = int(tree[tb + KT_PX0]), py0 = int(tree[tb + KT_PY0]);
    int pw = int(tree[tb + KT_PW]), ph = int(tree[tb + KT_PH]);
    int ia = max(int(floor(x0)), px0), ib = min(int(ceil(x1)) - 1, px0 + pw - 1);
    int ja = max(int(floor(y0)), py0), jb = min(int(ceil(y1)) - 1, py0 + ph - 1);
    uint ibase = tree[tb + KT_IMG_BASE];
    for (int py = ja; py <= jb; ++py) {
        PRECISE float oy = min(y1, float(py + 1)) - max(y0, float(py));
        if (!(oy > 0.0f)) continue;
        for (int px = ia; px <= ib; ++px) {
            PRECISE float ox = min(x1, float(px + 1)) - max(x0, float(px));
            if (!(ox > 0.0f)) continue;
            PRECISE float w = (ox * oy) * vol;
            int64_t wi = int64_t(floor(w * 268435456.0f + 0.5f));
            if (wi == 0) continue;
            uint o = (ibase + uint((py - py0) * pw + (px - px0))) * 5u;
            ATOMIC_ADD(simg[o], v0 * wi);
            ATOMIC_ADD(simg[o + 1u], v1 * wi);
            ATOMIC_ADD(simg[o + 2u], v2 * wi);
            ATOMIC_ADD(simg[o + 3u], wi);
            ATOMIC_ADD(simg[o + 4u], eq * wi);
        }
    }
}

KDAR_FN bool kdCoordLess(uint a, uint b, uint d) {
    float ca = spos[a * KD_MAXD + d], cb = spos[b * KD_MAXD + d];
    return ca < cb || (ca == cb && a < b);
}

// Median-split the effective box of leaf n until each cell holds one survivor.
KDAR_FN void kdFinalSplit(uint t, uint n, vec4 lo0, vec4 lo1, vec4 hi0, vec4 hi1, int vexp) {
    uint tb = t * KD_TREE_U;
    uint D = P.ip.x;
    float err = nstat[n * 4u];
    uint idx[KD_LEAF_MAX];
    uint m = 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdSurvives(s)) {
            if (m < KD_LEAF_MAX) {
                idx[m] = s;
                m = m + 1u;
            } else {
                ATOMIC_ADD(tree[tb + KT_DROPPED], 1u);
            }
        }
        s = snext[s];
    }
    // Sort once by sample index so the cell order does not depend on list order.
    for (uint i = 1u; i < m; ++i) {
        uint v = idx[i];
        uint q = i;
        while (q > 0u && v < idx[q - 1u]) {
            idx[q] = idx[q - 1u];
            q = q - 1u;
        }
        idx[q] = v;
    }
    uint stB[8], stE[8];
    float stBox[8 * 16];
    uint sp = 1u;
    stB[0] = 0u;
    stE[0] = m;
    for (uint d = 0u; d < KD_MAXD; ++d) {
        stBox[d] = kdGet(lo0, lo1, d);
        stBox[8u + d] = kdGet(hi0, hi1, d);
    }
    while (sp > 0u) {
        sp = sp - 1u;
        uint b = stB[sp], e = stE[sp];
        uint o = sp * 16u;
        vec4 l0 = vec4(stBox[o], stBox[o + 1u], stBox[o + 2u], stBox[o + 3u]);
        vec4 l1 = vec4(stBox[o + 4u], stBox[o + 5u], stBox[o + 6u], stBox[o + 7u]);
        vec4 h0 = vec4(stBox[o + 8u], stBox[o + 9u], stBox[o + 10u], stBox[o + 11u]);
        vec4 h1 = vec4(stBox[o + 12u], stBox[o + 13u], stBox[o + 14u], stBox[o + 15u]);
        uint dim = KD_NONE;
        float plane = 0.0f;
        uint h = b + (e - b) / 2u;
        uint tried = 0u;
        for (uint attempt = 0u; attempt < D && dim == KD_NONE && e - b > 1u && sp + 2u <= 8u;
             ++attempt) {
            uint best = 0u;
            float bestExt = -1.0f;
            for (uint d = 0u; d < D; ++d) {
                if ((tried & (1u << d)) != 0u) continue;
                float ext = (kdGet(h0, h1, d) - kdGet(l0, l1, d)) * P.scale[d];
                if (ext > bestExt) {
                    bestExt = ext;
                    best = d;
                }
            }
            tried = tried | (1u << best);
            for (uint i = b + 1u; i < e; ++i) {  // insertion sort of [b, e) by coordinate
                uint v = idx[i];
                uint q = i;
                while (q > b && kdCoordLess(v, idx[q - 1u], best)) {
                    idx[q] = idx[q - 1u];
                    q = q - 1u;
                }
                idx[q] = v;
            }
            float a = spos[idx[h - 1u] * KD_MAXD + best], c = spos[idx[h] * KD_MAXD + best];
            if (a < c) {
                PRECISE float mid = 0.5f * (a + c);
                if (!(mid > a)) mid = c;
                dim = best;
                plane = mid;
            }
        }
        if (dim == KD_NONE) {  // one survivor, or coincident samples: first one takes the cell
            if (e > b) {
                kdSplatCell(t, idx[b], l0, l1, h0, h1, err, true, vexp);
                ATOMIC_ADD(tree[tb + KT_DROPPED], e - b - 1u);
            }
            continue;
        }
        // Right half [h, e) at slot sp, left half [b, h) at sp+1 (popped first).
        uint r = sp * 16u, l = (sp + 1u) * 16u;
        for (uint d = 0u; d < 16u; ++d) {
            float v = stBox[o + d];
            stBox[r + d] = v;
            stBox[l + d] = v;
        }
        stBox[r + dim] = plane;
        stBox[l + 8u + dim] = plane;
        stB[sp] = h;
        stE[sp] = e;
        stB[sp + 1u] = b;
        stE[sp + 1u] = h;
        sp = sp + 2u;
    }
}

// Effective box of leaf n: core box cut by the planes of ancestors whose other
// child has survivors (heapNode holds survivor counts here).
KDAR_FN void kdEffectiveBox(uint t, uint n, OUT(vec4) lo0, OUT(vec4) lo1, OUT(vec4) hi0,
                            OUT(vec4) hi1) {
    lo0 = vec4(0.0f);
    lo1 = vec4(0.0f);
    hi0 = vec4(1.0f);
    hi1 = vec4(1.0f);
    for (uint d = 0u; d < P.ip.x; ++d) {
        kdSet(lo0, lo1, d, treeF[t * KD_TREE_F + d]);
        kdSet(hi0, hi1, d, treeF[t * KD_TREE_F + 8u + d]);
    }
    uint c = n;
    uint p = nlink[c * 4u + 3u];
    while (p != KD_NONE) {
        uint c0 = nlink[p * 4u];
        uint sib = c == c0 ? c0 + 1u : c0;
        if (heapNode[sib] > 0u) {
            for (uint d = 0u; d < P.ip.x; ++d) {
                float clo = nlo[c * KD_MAXD + d], chi = nhi[c * KD_MAXD + d];
                if (clo != nlo[p * KD_MAXD + d]) kdSet(lo0, lo1, d, max(kdGet(lo0, lo1, d), clo));
                if (chi != nhi[p * KD_MAXD + d]) kdSet(hi0, hi1, d, min(kdGet(hi0, hi1, d), chi));
            }
        }
        c = p;
        p = nlink[c * 4u + 3u];
    }
}

// Step 1, one sample s of tree t: per-pixel sample counts, outlier / non-finite
// counts, largest |value| of a survivor.
KDAR_FN void kdSplatSample(uint t, uint s) {
    uint tb = t * KD_TREE_U;
    if ((sflag[s] & (KD_S_OWN | KD_S_EVAL)) != (KD_S_OWN | KD_S_EVAL)) return;
    if (sout[s] == 1u) ATOMIC_ADD(tree[tb + KT_OUTLIERS], 1u);
    if (sout[s] == 2u) ATOMIC_ADD(tree[tb + KT_NONFINITE], 1u);
    if (kdSurvives(s)) {
        float m = max(abs(sval[s * 4u]), max(abs(sval[s * 4u + 1u]), abs(sval[s * 4u + 2u])));
        ATOMIC_MAX(tree[tb + KT_MAXABS], floatBitsToUint(m));
    }
    uint W = P.ir.x, H = P.ir.y;
    uint px = min(uint(spos[s * KD_MAXD] * float(W)), W - 1u);
    uint py = min(uint(spos[s * KD_MAXD + 1u] * float(H)), H - 1u);
    uint rx = px - tree[tb + KT_PX0], ry = py - tree[tb + KT_PY0];
    if (rx < tree[tb + KT_PW] && ry < tree[tb + KT_PH])
        ATOMIC_ADD(sspp[tree[tb + KT_IMG_BASE] + ry * tree[tb + KT_PW] + rx], 1u);
}

// Step 2, one node n of tree t (heapNode of the tree's nodes zeroed before):
// a leaf adds its survivor count to itself and every ancestor, so afterwards
// heapNode[n] = survivors in n's subtree.
KDAR_FN void kdSplatLeafCount(uint t, uint n) {
    if (!kdIsLeaf(n)) return;
    uint c = 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdSurvives(s)) c = c + 1u;
        s = snext[s];
    }
    if (c == 0u) return;
    uint a = n;
    while (a != KD_NONE) {
        ATOMIC_ADD(heapNode[a], c);
        a = nlink[a * 4u + 3u];
    }
}

// Fixed-point exponent of tree t's sub-image from its largest |value| (after step 1).
KDAR_FN int kdSplatExponent(uint t) {
    float maxAbs = uintBitsToFloat(tree[t * KD_TREE_U + KT_MAXABS]);
    int vexp = 0;
    if (maxAbs >= 1.17549435e-38f) {
        int e = int((floatBitsToUint(maxAbs) >> 23u) & 0xFFu) - 127;
        vexp = clamp(23 - e, -126, 126);
    }
    return vexp;
}

// Step 3, one node n of tree t: the root records the exponent and, when the tree
// has no survivors, splats its core with value 0; a leaf with survivors splats
// its final-split cells over its effective box.
KDAR_FN void kdSplatNode(uint t, uint n) {
    uint tb = t * KD_TREE_U;
    uint base = tree[tb + KT_NODE_BASE];
    int vexp = kdSplatExponent(t);
    vec4 lo0, lo1, hi0, hi1;
    if (n == base) {
        tree[tb + KT_VEXP] = uint(vexp);
        if (heapNode[base] == 0u) {
            kdEffectiveBox(t, base, lo0, lo1, hi0, hi1);
            kdSplatCell(t, 0u, lo0, lo1, hi0, hi1, 0.0f, false, vexp);
        }
    }
    if (!kdIsLeaf(n) || heapNode[n] == 0u) return;
    kdEffectiveBox(t, n, lo0, lo1, hi0, hi1);
    kdFinalSplit(t, n, lo0, lo1, hi0, hi1, vexp);
}

// The three steps over tree t in order (the CPU reference's invocation). Runs
// once per wave: the counters of step 1 (KT_OUTLIERS, KT_NONFINITE, KT_MAXABS,
// KT_DROPPED) accumulate from the 0 that allocation leaves. heapNode is zeroed
// over the tree's whole node range, as the GPU fills the whole buffer.
KDAR_FN void kdSplatTree(uint t) {
    uint tb = t * KD_TREE_U;
    uint base = tree[tb + KT_NODE_BASE];
    uint nend = base + tree[tb + KT_NODE_COUNT];
    uint sb = tree[tb + KT_SAMPLE_BASE];
    uint se = sb + tree[tb + KT_SAMPLE_COUNT];
    for (uint s = sb; s < se; ++s) kdSplatSample(t, s);
    for (uint n = base; n < base + tree[tb + KT_NODE_CAP]; ++n) heapNode[n] = 0u;
    for (uint n = base; n < nend; ++n) kdSplatLeafCount(t, n);
    for (uint n = base; n < nend; ++n) kdSplatNode(t, n);
}

#endif
