// splat.h — reconstruction of a tree's subspace into its sub-image (paper §6,
// §6.2; DESIGN.md reconstruction; docs/sampler.md "Reconstruction"). Shared by
// GLSL and C++.
//
// Three steps, each with bounded work per invocation (lavapipe ends an
// invocation after 65535 loop iterations, VULKAN-FACTS):
//   kdSplatSample(t, s)    one sample: samples per pixel, outlier / non-finite counts;
//   kdSplatLeafCount(t, n) one leaf: its survivors, added to itself and its
//                          ancestors (heapNode = survivors of the subtree);
//   kdSplatPixel(t, p)     one pixel of the sub-image: walks the tree's leaves
//                          whose cells overlap the pixel and sums them, in a
//                          fixed order, into the pixel's accumulators (accum.h).
// Steps 1–2 use integer ATOMIC_ADD (exact, commutative); step 3 writes only its
// own pixel's record. So no result depends on scheduling.
//
// Survivors: own samples with a value and no removal verdict. Cells: a subtree
// without survivors merges into its sibling, i.e. a leaf's cell E is the core
// box cut only by the split planes of ancestors whose other child has
// survivors, so the cells of all leaves (and of all subspaces) tile [0,1)^D.
// Volumes are in pixel units: x, y in pixels, the other dimensions in [0,1),
// so a pixel's slab has volume 1.
//
// Estimators (P.iq.w & KD_FLAG_CELLS picks):
//   density (default) — pixel = Σ_{s in pixel} v_s w_s / Σ_{s in pixel} w_s, w_s
//     the weight its generation gave it (the volume it stands for, generation.h)
//     times the generation's share: the weights undo the adaptive density, and
//     only samples inside the pixel contribute, so nothing leaks into a footprint
//     where the integrand is 0.
//   cells (the paper's Eq. 10) — each leaf's cell is median-split to one
//     survivor per cell and each cell adds value × (its overlap with the pixel
//     slab); cells may carry a value across pixel borders.
// Both also record the fallback every pixel gets: each leaf's mean over its
// cell's overlap with the pixel (used for a pixel that no sample landed in), the
// overlap itself (the weight AOV: the overlaps of a pixel sum to 1) and the
// leaf's log2 error weighted by it (the error AOV).
#ifndef KDAR_KDTREE_SPLAT_H
#define KDAR_KDTREE_SPLAT_H
#include "accum.h"
#include "steer.h"

struct KdPixelAcc {
    float m[KD_ACC_N];
    int e[KD_ACC_N];
};

KDAR_FN void kdAcc(INOUT(KdPixelAcc) a, uint i, float x, float y) { kdAccAdd(a.m[i], a.e[i], x, y); }

// Pixel column / row of a sample (the same rule as the spp count).
KDAR_FN uint kdPixelX(uint s) { return kdPixelOf(spos[s * KD_MAXD], P.ir.x); }
KDAR_FN uint kdPixelY(uint s) { return kdPixelOf(spos[s * KD_MAXD + 1u], P.ir.y); }

// Leaf n adds its survivors to itself and every ancestor (heapNode); returns them.
KDAR_FN uint kdCountLeaf(uint n) {
    if (!kdIsLeaf(n)) return 0u;
    uint c = 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdSurvives(s)) c = c + 1u;
        s = snext[s];
    }
    if (c == 0u) return 0u;
    uint a = n;
    while (a != KD_NONE) {
        ATOMIC_ADD(heapNode[a], c);
        a = nlink[a * 4u + 3u];
    }
    return c;
}

// Cell of leaf n: the core box cut by the planes of ancestors whose other child
// has survivors (heapNode holds the counts).
KDAR_FN void kdEffectiveBox(uint t, uint n, OUT(vec4) lo0, OUT(vec4) lo1, OUT(vec4) hi0, OUT(vec4) hi1) {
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

// Volume of a box in the dimensions after x and y (flushed below 2^-100).
KDAR_FN PRECISE float kdVolOther(vec4 lo0, vec4 lo1, vec4 hi0, vec4 hi1) {
    PRECISE float vol = 1.0f;
    for (uint d = 2u; d < P.ip.x; ++d) {
        vol = vol * (kdGet(hi0, hi1, d) - kdGet(lo0, lo1, d));
        if (vol < 7.88860905e-31f) vol = 0.0f;  // 2^-100: explicit flush, no denormals
    }
    return vol;
}

// Overlap (pixel units) of [lo, hi) (unit coordinates along an axis of `res`
// pixels) with pixel [p, p+1).
KDAR_FN PRECISE float kdOverlap1(float lo, float hi, float res, float p) {
    PRECISE float a = lo * res, b = hi * res;
    PRECISE float o = min(b, p + 1.0f) - max(a, p);
    return o > 0.0f ? o : 0.0f;
}

// Cell (box) of survivor s: adds its value × its overlap with pixel (px, py) to
// the estimate (the cells estimator).
KDAR_FN void kdSplatCell(INOUT(KdPixelAcc) a, uint s, vec4 lo0, vec4 lo1, vec4 hi0, vec4 hi1, float px,
                         float py) {
    PRECISE float ov = kdOverlap1(lo0.x, hi0.x, float(P.ir.x), px) * kdOverlap1(lo0.y, hi0.y, float(P.ir.y), py);
    PRECISE float w = ov * kdVolOther(lo0, lo1, hi0, hi1);
    if (!(w > 0.0f)) return;
    for (uint c = 0u; c < 3u; ++c) kdAcc(a, KD_ACC_NUM + c, sval[s * 4u + c], w);
    kdAcc(a, KD_ACC_DEN, 1.0f, w);
}

KDAR_FN bool kdCoordLess(uint a, uint b, uint d) {
    float ca = spos[a * KD_MAXD + d], cb = spos[b * KD_MAXD + d];
    return ca < cb || (ca == cb && a < b);
}

// The cells estimator inside leaf n: median-split its cell (longest scaled
// dimension first, plane midway between the two median samples) until each cell
// holds one survivor, and splat the cells that overlap pixel (px, py). Returns
// the survivors it could not give a cell: coincident ones (counted by the pixel
// holding the cell's lower corner, so once) and those beyond KD_LEAF_MAX
// (counted by kdSplatLeafCount).
KDAR_FN uint kdFinalSplit(INOUT(KdPixelAcc) a, uint n, vec4 lo0, vec4 lo1, vec4 hi0, vec4 hi1, float px,
                          float py) {
    uint D = P.ip.x;
    uint idx[KD_LEAF_MAX];
    uint m = 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdSurvives(s) && m < KD_LEAF_MAX) {
            idx[m] = s;
            m = m + 1u;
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
    uint dropped = 0u;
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
        // A cell that does not reach the pixel cannot hold a part that does.
        if (!(kdOverlap1(l0.x, h0.x, float(P.ir.x), px) > 0.0f) ||
            !(kdOverlap1(l0.y, h0.y, float(P.ir.y), py) > 0.0f))
            continue;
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
            float ca = spos[idx[h - 1u] * KD_MAXD + best], cc = spos[idx[h] * KD_MAXD + best];
            if (ca < cc) {
                PRECISE float mid = 0.5f * (ca + cc);
                if (!(mid > ca)) mid = cc;
                dim = best;
                plane = mid;
            }
        }
        if (dim == KD_NONE) {  // one survivor, or coincident samples: the first one takes the cell
            if (e > b) {
                kdSplatCell(a, idx[b], l0, l1, h0, h1, px, py);
                if (floor(l0.x * float(P.ir.x)) == px && floor(l0.y * float(P.ir.y)) == py)
                    dropped = dropped + (e - b - 1u);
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
    return dropped;
}

// Step 1, one sample s of tree t: per-pixel sample counts, outlier / non-finite counts.
KDAR_FN void kdSplatSample(uint t, uint s) {
    uint tb = t * KD_TREE_U;
    if ((sflag[s] & (KD_S_OWN | KD_S_EVAL)) != (KD_S_OWN | KD_S_EVAL)) return;
    if ((sflag[s] & KD_S_DIRECT) != 0u) return;  // counted at its insert (insert.h kdInsertDirect)
    if (sout[s] == 1u) ATOMIC_ADD(tree[tb + KT_OUTLIERS], 1u);
    if (sout[s] == 2u) ATOMIC_ADD(tree[tb + KT_NONFINITE], 1u);
    uint rx = kdPixelX(s) - tree[tb + KT_PX0], ry = kdPixelY(s) - tree[tb + KT_PY0];
    if (rx < tree[tb + KT_PW] && ry < tree[tb + KT_PH])
        ATOMIC_ADD(sspp[tree[tb + KT_IMG_BASE] + ry * tree[tb + KT_PW] + rx], 1u);
}

// Step 2, one node n of tree t (heapNode of the tree's nodes zeroed before):
// a leaf adds its survivor count to itself and every ancestor, so afterwards
// heapNode[n] = survivors in n's subtree. The cells estimator gives at most
// KD_LEAF_MAX survivors of a leaf a cell: the rest are counted as dropped.
KDAR_FN void kdSplatLeafCount(uint t, uint n) {
    uint c = kdCountLeaf(n);
    if ((P.iq.w & KD_FLAG_CELLS) != 0u && c > KD_LEAF_MAX)
        ATOMIC_ADD(tree[t * KD_TREE_U + KT_DROPPED], c - KD_LEAF_MAX);
}

// Leaf n (with survivors) and pixel (px, py): the estimator's part, the fallback,
// the cover and the error. Returns the survivors it dropped (cells only).
KDAR_FN uint kdSplatLeafInPixel(uint t, uint n, INOUT(KdPixelAcc) a, uint px, uint py) {
    vec4 lo0, lo1, hi0, hi1;
    kdEffectiveBox(t, n, lo0, lo1, hi0, hi1);
    float fx = float(px), fy = float(py);
    PRECISE float volOther = kdVolOther(lo0, lo1, hi0, hi1);
    PRECISE float cover = (kdOverlap1(lo0.x, hi0.x, float(P.ir.x), fx) *
                           kdOverlap1(lo0.y, hi0.y, float(P.ir.y), fy)) * volOther;
    if (!(cover > 0.0f)) return 0u;
    PRECISE float fb = cover / float(heapNode[n]);  // a survivor's share of the leaf mean over the overlap
    bool density = (P.iq.w & KD_FLAG_CELLS) == 0u;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdSurvives(s)) {
            for (uint c = 0u; c < 3u; ++c) kdAcc(a, KD_ACC_FB + c, sval[s * 4u + c], fb);
            if (density && kdPixelX(s) == px && kdPixelY(s) == py) {
                PRECISE float w = saux[s * 4u + 3u];  // 0 for stage-1 samples: they only steer
                for (uint c = 0u; c < 3u; ++c) kdAcc(a, KD_ACC_NUM + c, sval[s * 4u + c], w);
                kdAcc(a, KD_ACC_DEN, 1.0f, w);
            }
        }
        s = snext[s];
    }
    kdAcc(a, KD_ACC_COVER, 1.0f, cover);
    kdAcc(a, KD_ACC_ERR, nstat[n * 4u], cover);
    if (!density) return kdFinalSplit(a, n, lo0, lo1, hi0, hi1, fx, fy);
    return 0u;
}

// KD_FLAG_STEER (steer.h), pixel record `a` of tree t, pixel (px, py), before
// the splat adds to it: the darts' plain sums (weight 1 each, insert.h) become
// vol × their mean and the weight the cell's volume, so that the records of one
// pixel in several trees add as strata.
KDAR_FN void kdSteerNormalise(uint t, uint px, uint py, INOUT(KdPixelAcc) a) {
    if (a.m[KD_ACC_DEN] == 0.0f) return;
    PRECISE float n = a.m[KD_ACC_DEN] * uintBitsToFloat(uint(a.e[KD_ACC_DEN] + 127) << 23u);  // exact: a count
    PRECISE float vol = kdSteerVolume(t, px, py);
    PRECISE float s = vol / n;
    bool zero = !(s >= 1.17549435e-38f);
    for (uint c = KD_ACC_NUM; c < KD_ACC_NUM + 3u; ++c) {
        a.m[c] = zero ? 0.0f : a.m[c] * kdMantissaOf(s);
        a.e[c] = zero ? 0 : a.e[c] + kdExponentOf(s);
    }
    a.m[KD_ACC_DEN] = zero ? 0.0f : vol;
    a.e[KD_ACC_DEN] = 0;
}

// Step 3, pixel p (0 .. pw·ph − 1) of tree t's sub-image: depth first over the
// nodes whose cells overlap the pixel (child 0 before child 1), so the sums run
// in one fixed order. A tree without survivors covers its core with value 0.
KDAR_FN void kdSplatPixel(uint t, uint p) {
    uint tb = t * KD_TREE_U;
    uint pw = tree[tb + KT_PW];
    uint px = tree[tb + KT_PX0] + p % pw, py = tree[tb + KT_PY0] + p / pw;
    float fx = float(px), fy = float(py);
    float W = float(P.ir.x), H = float(P.ir.y);
    KdPixelAcc a;
    for (uint i = 0u; i < KD_ACC_N; ++i) {
        a.m[i] = 0.0f;
        a.e[i] = 0;
    }
    uint o = (tree[tb + KT_IMG_BASE] + p) * KD_IMG_WORDS;
    bool ownDarts = false;
    if ((P.iq.w & KD_FLAG_DIRECT) != 0u) {  // the darts' sums, added at their insert (insert.h)
        for (uint i = KD_ACC_NUM; i <= KD_ACC_DEN; ++i) {
            a.m[i] = uintBitsToFloat(simg[o + 2u * i]);
            a.e[i] = int(simg[o + 2u * i + 1u]);
        }
        if (kdSteered()) {
            kdSteerNormalise(t, px, py, a);
            ownDarts = a.m[KD_ACC_DEN] > 0.0f;
        }
    }
    // Steered, a stratum with a finite dart is the pixel's estimate on its own
    // (its darts' mean, above): stage 1's samples only steer, so the tree's
    // cells have nothing to add (their fallback is read only where no dart
    // landed). Its cover is its volume (the cells' overlaps sum to it) and its
    // error the one that planned its generation 2 (steer.h); no walk of the
    // tree (which cost a tenth of a 4-spp render). The rest take the walk.
    if (ownDarts) {
        PRECISE float vol = a.m[KD_ACC_DEN];  // exponent 0: kdSteerNormalise stored vol itself
        kdAcc(a, KD_ACC_COVER, 1.0f, vol);
        kdAcc(a, KD_ACC_ERR, uintBitsToFloat(simg[o + KD_IMG_STEER]), vol);
        for (uint i = 0u; i < KD_ACC_N; ++i) {
            simg[o + 2u * i] = floatBitsToUint(a.m[i]);
            simg[o + 2u * i + 1u] = uint(a.e[i]);
        }
        simg[o + KD_IMG_DROPPED] = 0u;
        return;
    }
    uint dropped = 0u;
    uint root = tree[tb + KT_NODE_BASE];
    if (heapNode[root] == 0u) {
        vec4 lo0, lo1, hi0, hi1;
        kdEffectiveBox(t, root, lo0, lo1, hi0, hi1);
        kdAcc(a, KD_ACC_COVER, 1.0f,
              (kdOverlap1(lo0.x, hi0.x, W, fx) * kdOverlap1(lo0.y, hi0.y, H, fy)) * kdVolOther(lo0, lo1, hi0, hi1));
    } else {
        // Stack of nodes with the x/y extent of their cells (cut only where both
        // children have survivors, as kdEffectiveBox does).
        uint stack[KD_STACK];
        float sx0[KD_STACK], sx1[KD_STACK], sy0[KD_STACK], sy1[KD_STACK];
        uint sp = 1u;
        stack[0] = root;
        sx0[0] = treeF[t * KD_TREE_F];
        sx1[0] = treeF[t * KD_TREE_F + 8u];
        sy0[0] = treeF[t * KD_TREE_F + 1u];
        sy1[0] = treeF[t * KD_TREE_F + 9u];
        while (sp > 0u) {
            sp = sp - 1u;
            uint n = stack[sp];
            float x0 = sx0[sp], x1 = sx1[sp], y0 = sy0[sp], y1 = sy1[sp];
            if (!(kdOverlap1(x0, x1, W, fx) > 0.0f) || !(kdOverlap1(y0, y1, H, fy) > 0.0f)) continue;
            if (kdIsLeaf(n)) {
                dropped = dropped + kdSplatLeafInPixel(t, n, a, px, py);
                continue;
            }
            uint c0 = nlink[n * 4u];
            uint dim = 0u;
            while (dim + 1u < P.ip.x && nhi[c0 * KD_MAXD + dim] == nhi[n * KD_MAXD + dim]) dim = dim + 1u;
            float plane = nhi[c0 * KD_MAXD + dim];
            bool both = heapNode[c0] > 0u && heapNode[c0 + 1u] > 0u;
            if (sp + 2u > KD_STACK) {  // deeper than any tree the sizing allows: say so
                dropped = dropped + heapNode[n];
                continue;
            }
            for (uint k = 0u; k < 2u; ++k) {  // child 1 first on the stack: child 0 pops first
                uint c = c0 + 1u - k;
                if (heapNode[c] == 0u) continue;
                stack[sp] = c;
                sx0[sp] = x0;
                sx1[sp] = x1;
                sy0[sp] = y0;
                sy1[sp] = y1;
                if (both && dim == 0u) {
                    if (c == c0) sx1[sp] = min(x1, plane);
                    else sx0[sp] = max(x0, plane);
                }
                if (both && dim == 1u) {
                    if (c == c0) sy1[sp] = min(y1, plane);
                    else sy0[sp] = max(y0, plane);
                }
                sp = sp + 1u;
            }
        }
    }
    for (uint i = 0u; i < KD_ACC_N; ++i) {
        simg[o + 2u * i] = floatBitsToUint(a.m[i]);
        simg[o + 2u * i + 1u] = uint(a.e[i]);
    }
    simg[o + KD_IMG_DROPPED] = dropped;
}

#endif
