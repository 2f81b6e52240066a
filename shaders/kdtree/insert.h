// insert.h — one round of a tree's loop around the trace dispatch (paper §4,
// §5; DESIGN.md §3 stage 2.2–2.3; generation.h): select K darts' leaves, then
// insert the evaluated darts and split. Shared by GLSL and C++.
//
// Invocation mapping: one invocation = one tree t (kdSelect, kdInsertDart k).
// It touches only tree t's nodes, samples, heap, plan and dart slots t·K ..
// t·K+K-1, darts in a fixed order (k = 0..K-1), so the result does not depend on
// scheduling.
//
// Stage 1 (one tree, P.ir.w = 0) is the paper's loop: the leaf of largest error
// (the heap) gets the next dart, its error is recomputed after the insertion.
// Stage 2 (P.ir.w = G generations) hands out the darts of the current
// generation's plan in order: dart q goes to the stratum whose range holds q.
// Every dart lies in its leaf ∩ core (kdThrowDart), so no dart is a fake: the
// border extension brings the neighbours' stage-1 samples, for the error metric.
#ifndef KDAR_KDTREE_INSERT_H
#define KDAR_KDTREE_INSERT_H
#include "accum.h"

// An evaluation's radiance as the sampler keeps it: all 0 when any channel is
// NaN or Inf (returns false), denormals flushed; fy its luminance.
KDAR_FN bool kdCleanValue(float r, float g, float b, OUT(float) fr, OUT(float) fg, OUT(float) fb, OUT(float) fy) {
    bool ok = kdFinite(r) && kdFinite(g) && kdFinite(b);
    fr = ok ? kdFlushDenormal(r) : 0.0f;
    fg = ok ? kdFlushDenormal(g) : 0.0f;
    fb = ok ? kdFlushDenormal(b) : 0.0f;
    fy = kdFlushDenormal(kdLuminance(fr, fg, fb));
    return ok;
}

// Value of sample s from an evaluation; flags NONFINITE (value zeroed) when any
// channel is NaN or Inf.
KDAR_FN void kdWriteValue(uint s, float r, float g, float b, float dep, float vx, float vy) {
    float fr, fg, fb, fy;
    bool ok = kdCleanValue(r, g, b, fr, fg, fb, fy);
    sval[s * 4u] = fr;
    sval[s * 4u + 1u] = fg;
    sval[s * 4u + 2u] = fb;
    sval[s * 4u + 3u] = fy;
    saux[s * 4u] = isnan(dep) ? 0.0f : kdFlushDenormal(dep);
    saux[s * 4u + 1u] = kdFinite(vx) ? kdFlushDenormal(vx) : 0.0f;
    saux[s * 4u + 2u] = kdFinite(vy) ? kdFlushDenormal(vy) : 0.0f;
    saux[s * 4u + 3u] = 0.0f;
    if (!ok) sflag[s] = sflag[s] | KD_S_NONFINITE;
}

// Fill tree t's dart slots: min(K, darts left in this generation) of them.
// ddat[j] = (leaf or stratum node (steered: stratum pixel record), KD_D_VALID,
// the dart's index among the stratum's darts (stage 2; kdThrowDart replaces it
// by its rejected tries), darts planned for the stratum (stage 2) or 0).
KDAR_FN void kdSelect(uint t) {
    uint K = P.ip.w;
    uint tb = t * KD_TREE_U;
    uint end = tree[tb + KT_GEN_END], done = tree[tb + KT_OWN_DONE];
    uint want = min(K, end > done ? end - done : 0u);
    uint got = 0u;
    if (P.ir.w == 0u) {
        while (got < want) {
            uint n = kdHeapPop(t);
            if (n == KD_NONE) break;
            ddat[(t * K + got) * 4u] = n;
            ddat[(t * K + got) * 4u + 3u] = 0u;
            ddat[(t * K + got) * 4u + 1u] = KD_D_VALID;
            got = got + 1u;
        }
    } else {
        uint base = kdPlanBase(t);
        // Plan entries q are consecutive and the strata's ends ascend, so after one
        // search the stratum of each next entry is found by walking on (at most the
        // round's entries plus its strata steps): the same k as kdStratumOf(t, q).
        uint k = want > 0u ? kdStratumOf(t, tree[tb + KT_PLAN_NEXT]) : 0u;
        for (; got < want; ++got) {
            uint q = tree[tb + KT_PLAN_NEXT] + got;
            while (nplan[(base + k) * 2u + 1u] <= q) k = k + 1u;
            uint n = kdStratumDarts(t, k);
            ddat[(t * K + got) * 4u] = nplan[(base + k) * 2u];
            // Its part of the stratum (steered generation 2: after generation 1's
            // darts, which kdGenPlan kept in heapNode).
            uint after = kdSteered() && tree[tb + KT_GEN] == 2u ? heapNode[base + k] : 0u;
            ddat[(t * K + got) * 4u + 2u] = after + q - (nplan[(base + k) * 2u + 1u] - n);
            ddat[(t * K + got) * 4u + 3u] = n;
            ddat[(t * K + got) * 4u + 1u] = KD_D_VALID;
        }
        tree[tb + KT_PLAN_NEXT] = tree[tb + KT_PLAN_NEXT] + got;
    }
    for (uint k = got; k < K; ++k) ddat[(t * K + k) * 4u + 1u] = 0u;
    tree[tb + KT_ROUND_DARTS] = got;
}

KDAR_FN uint kdFnv(uint h, uint word) { return (h ^ word) * KD_FNV_PRIME; }

// Weight of stage-2 dart j of tree t thrown in `stratum`: c_g · vol(stratum ∩
// core) / n in pixel units (generation.h), 0 below FLT_MIN (no denormals).
KDAR_FN PRECISE float kdDartWeight(uint t, uint j, uint stratum) {
    uint tb = t * KD_TREE_U;
    PRECISE float share = float(tree[tb + KT_GEN_SIZE]) / float(tree[tb + KT_BUDGET]);
    PRECISE float w = (kdCorePixelVolume(t, stratum) / float(ddat[j * 4u + 3u])) * share;
    return w < 1.17549435e-38f ? 0.0f : w;
}

// KD_FLAG_DIRECT (one generation, density estimator, no kNN: nothing reads a
// stage-2 sample after its pixel has it): dart j of tree t adds v·w and w to its
// pixel's accumulators (splat.h's KD_ACC_NUM, KD_ACC_DEN), counts in its pixel's
// spp and in the tree's hashes, and is not stored (KD_FLAG_DIRECT_KEEP: stored,
// unlinked, for the accuracy shadow). One invocation per tree inserts its darts
// in slot order and a tree's pixels are its own, so the sums do not depend on
// scheduling; the splat then adds the rest of each pixel in its fixed order.
KDAR_FN void kdInsertDirect(uint t, uint j) {
    uint tb = t * KD_TREE_U;
    uint leaf = ddat[j * 4u];
    uint D = P.ip.x;
    tree[tb + KT_OWN_DONE] = tree[tb + KT_OWN_DONE] + 1u;
    float r = dval[j * 4u], g = dval[j * 4u + 1u], b = dval[j * 4u + 2u];
    float fr, fg, fb, fy;
    bool ok = kdCleanValue(r, g, b, fr, fg, fb, fy);
    // Steered: weight 1, the splat turns the sums into vol × the stratum's mean (splat.h).
    PRECISE float w = kdSteered() ? 1.0f : kdDartWeight(t, j, leaf);
    uint flags = KD_S_OWN | KD_S_EVAL | KD_S_NEW | (tree[tb + KT_GEN] << KD_S_GEN_SHIFT);
    uint h = kdFnv(tree[tb + KT_HASH], flags | (ok ? 0u : KD_S_NONFINITE));
    uint ph = kdFnv(tree[tb + KT_PHASH], flags);
    for (uint d = 0u; d < D; ++d) {
        h = kdFnv(h, floatBitsToUint(dpos[j * KD_MAXD + d]));
        ph = kdFnv(ph, floatBitsToUint(dpos[j * KD_MAXD + d]));
    }
    h = kdFnv(kdFnv(kdFnv(kdFnv(h, floatBitsToUint(fr)), floatBitsToUint(fg)), floatBitsToUint(fb)), floatBitsToUint(fy));
    tree[tb + KT_HASH] = h;
    tree[tb + KT_PHASH] = ph;
    // Its pixel (kdPixelOf, the splat's rule): inside the tree's sub-image, since
    // the dart lies in its stratum ∩ core.
    uint px = kdPixelOf(dpos[j * KD_MAXD], P.ir.x);
    uint py = kdPixelOf(dpos[j * KD_MAXD + 1u], P.ir.y);
    uint rx = px - tree[tb + KT_PX0], ry = py - tree[tb + KT_PY0];
    if (rx < tree[tb + KT_PW] && ry < tree[tb + KT_PH]) {
        uint p = tree[tb + KT_IMG_BASE] + ry * tree[tb + KT_PW] + rx;
        sspp[p] = sspp[p] + 1u;
        if (ok) {
            uint o = p * KD_IMG_WORDS;
            if (kdSteered()) kdSteerRecord(o, fy);  // for its neighbours' generation 2 (steer.h)
            for (uint c = 0u; c < 4u; ++c) {  // r, g, b into KD_ACC_NUM + c, then 1 into KD_ACC_DEN
                uint a = c < 3u ? KD_ACC_NUM + c : KD_ACC_DEN;
                float m = uintBitsToFloat(simg[o + 2u * a]);
                int e = int(simg[o + 2u * a + 1u]);
                kdAccAdd(m, e, c == 0u ? fr : (c == 1u ? fg : (c == 2u ? fb : 1.0f)), w);
                simg[o + 2u * a] = floatBitsToUint(m);
                simg[o + 2u * a + 1u] = uint(e);
            }
        }
    }
    if (!ok) tree[tb + KT_NONFINITE] = tree[tb + KT_NONFINITE] + 1u;
    if ((P.iq.w & KD_FLAG_DIRECT_KEEP) != 0u && tree[tb + KT_SAMPLE_COUNT] < tree[tb + KT_SAMPLE_CAP]) {
        uint s = tree[tb + KT_SAMPLE_BASE] + tree[tb + KT_SAMPLE_COUNT];
        tree[tb + KT_SAMPLE_COUNT] = tree[tb + KT_SAMPLE_COUNT] + 1u;
        for (uint d = 0u; d < KD_MAXD; ++d) spos[s * KD_MAXD + d] = dpos[j * KD_MAXD + d];
        sflag[s] = flags | KD_S_DIRECT;
        kdWriteValue(s, r, g, b, daux[j * 4u], daux[j * 4u + 1u], daux[j * 4u + 2u]);
        saux[s * 4u + 3u] = w;
        sout[s] = 0u;
        snext[s] = KD_NONE;
    }
}

// Insert dart k of tree t's round (its value in dval/daux); a no-op for k >= the
// round's darts. Stage 2: the dart goes down from its stratum to the leaf that
// holds it and weighs c_g · vol(stratum ∩ core) / n (generation.h). The GPU runs
// the darts in chunks of a few per dispatch (each invocation's work stays
// bounded: lavapipe ends any invocation after 65535 loop iterations,
// VULKAN-FACTS); the CPU runs k = 0..K-1 in one call (kdInsertRound).
KDAR_FN bool kdDirectDarts() { return P.ir.w != 0u && (P.iq.w & KD_FLAG_DIRECT) != 0u; }

// Dart k of tree t's round: its slot j, its rejected tries counted; KD_NONE for
// k >= the round's darts.
KDAR_FN uint kdTakeDart(uint t, uint k) {
    uint tb = t * KD_TREE_U;
    if (k >= tree[tb + KT_ROUND_DARTS]) return KD_NONE;
    uint j = t * P.ip.w + k;
    tree[tb + KT_REJECTED] = tree[tb + KT_REJECTED] + ddat[j * 4u + 2u];
    return j;
}

KDAR_FN void kdInsertDart(uint t, uint k) {
    uint tb = t * KD_TREE_U;
    uint j = kdTakeDart(t, k);
    if (j == KD_NONE) return;
    uint leaf = ddat[j * 4u];
    if (kdDirectDarts()) {
        kdInsertDirect(t, j);
        return;
    }
    if (tree[tb + KT_SAMPLE_COUNT] >= tree[tb + KT_SAMPLE_CAP]) {  // unreachable by sizing
        if (P.ir.w == 0u) kdHeapPush(t, leaf);
        return;
    }
    uint s = tree[tb + KT_SAMPLE_BASE] + tree[tb + KT_SAMPLE_COUNT];
    tree[tb + KT_SAMPLE_COUNT] = tree[tb + KT_SAMPLE_COUNT] + 1u;
    for (uint d = 0u; d < KD_MAXD; ++d) spos[s * KD_MAXD + d] = dpos[j * KD_MAXD + d];
    sflag[s] = KD_S_OWN | KD_S_EVAL | KD_S_NEW | (tree[tb + KT_GEN] << KD_S_GEN_SHIFT);
    kdWriteValue(s, dval[j * 4u], dval[j * 4u + 1u], dval[j * 4u + 2u], daux[j * 4u], daux[j * 4u + 1u],
                 daux[j * 4u + 2u]);
    tree[tb + KT_OWN_DONE] = tree[tb + KT_OWN_DONE] + 1u;
    sout[s] = 0u;
    if (P.ir.w != 0u) {
        saux[s * 4u + 3u] = kdDartWeight(t, j, leaf);
        vec4 q0 = vec4(0.0f), q1 = vec4(0.0f);
        for (uint d = 0u; d < P.ip.x; ++d) kdSet(q0, q1, d, spos[s * KD_MAXD + d]);
        while (!kdIsLeaf(leaf)) leaf = kdChildToward(leaf, q0, q1);
    }
    kdLinkSample(leaf, s);
    bool split = kdSplit(t, leaf);
    if (P.ir.w != 0u) return;  // stage 2 needs no heap: the plan decides
    if (split) {
        uint c0 = nlink[leaf * 4u];
        kdHeapPush(t, c0);
        kdHeapPush(t, c0 + 1u);
    } else {
        kdLeafError(leaf, tree[tb + KT_VIS]);
        kdHeapPush(t, leaf);
    }
}

// After the round's last dart: the RNG index moves on, the round is counted.
KDAR_FN void kdEndRound(uint t) {
    uint tb = t * KD_TREE_U;
    uint darts = tree[tb + KT_ROUND_DARTS];
    tree[tb + KT_DART_COUNTER] = tree[tb + KT_DART_COUNTER] + darts;
    if (darts > 0u) tree[tb + KT_ROUNDS] = tree[tb + KT_ROUNDS] + 1u;
}

// The whole insert step of a round, darts in slot order (the CPU reference).
KDAR_FN void kdInsertRound(uint t) {
    for (uint k = 0u; k < P.ip.w; ++k) kdInsertDart(t, k);
    kdEndRound(t);
}

#endif
