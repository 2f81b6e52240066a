// insert.h — one round of a tree's adaptive loop around the trace dispatch
// (paper §4, §5; DESIGN.md §3 stage 2.2–2.3): select K leaves, then insert the
// evaluated darts, recompute errors, split. Shared by GLSL and C++.
//
// Invocation mapping: one invocation = one tree t (kdSelect, kdInsertDart k).
// It touches only tree t's nodes, samples, heap and dart slots t·K .. t·K+K-1,
// darts in a fixed order (k = 0..K-1), so the result does not depend on scheduling.
//
// Fake rule (DESIGN §3 stage 2.2): a dart outside the core is a fake: inserted
// (position only, spacing and splitting), never evaluated, not counted toward
// Bi. Once the tree has KT_FAKE_CAP fakes, candidates come from leaf ∩ core and
// leaves that do not touch the core leave the heap for good; every later dart
// is then an own sample, so the loop ends after at most Bi + cap + K darts.
#ifndef KDAR_KDTREE_INSERT_H
#define KDAR_KDTREE_INSERT_H

// Value of sample s from an evaluation; flags NONFINITE (value zeroed) when any
// channel is NaN or Inf.
KDAR_FN void kdWriteValue(uint s, float r, float g, float b, float dep, float vx, float vy) {
    bool ok = kdFinite(r) && kdFinite(g) && kdFinite(b);
    sval[s * 4u] = ok ? r : 0.0f;
    sval[s * 4u + 1u] = ok ? g : 0.0f;
    sval[s * 4u + 2u] = ok ? b : 0.0f;
    sval[s * 4u + 3u] = ok ? kdLuminance(r, g, b) : 0.0f;
    saux[s * 4u] = isnan(dep) ? 0.0f : dep;
    saux[s * 4u + 1u] = kdFinite(vx) ? vx : 0.0f;
    saux[s * 4u + 2u] = kdFinite(vy) ? vy : 0.0f;
    saux[s * 4u + 3u] = 0.0f;
    if (!ok) sflag[s] = sflag[s] | KD_S_NONFINITE;
}

// Pop up to min(K, Bi - own done) leaves into the tree's dart slots.
KDAR_FN void kdSelect(uint t) {
    uint K = P.ip.w;
    uint tb = t * KD_TREE_U;
    uint remaining = tree[tb + KT_BUDGET] - tree[tb + KT_OWN_DONE];
    uint want = min(K, remaining);
    bool capped = tree[tb + KT_FAKES] >= tree[tb + KT_FAKE_CAP];
    uint got = 0u;
    while (got < want) {
        uint n = kdHeapPop(t);
        if (n == KD_NONE) break;
        if (capped && !kdTouchesCore(t, n)) continue;
        ddat[(t * K + got) * 4u] = n;
        ddat[(t * K + got) * 4u + 1u] = KD_D_VALID;
        got = got + 1u;
    }
    for (uint k = got; k < K; ++k) ddat[(t * K + k) * 4u + 1u] = 0u;
    tree[tb + KT_ROUND_DARTS] = got;
}

// Insert dart k of tree t's round (values in dval/daux for non-fakes); a no-op
// for k >= the round's darts. The GPU runs one dispatch per k (each invocation's
// work stays bounded: lavapipe ends any invocation after 65535 loop iterations,
// VULKAN-FACTS); the CPU runs k = 0..K-1 in one call (kdInsertRound).
KDAR_FN void kdInsertDart(uint t, uint k) {
    uint K = P.ip.w;
    uint tb = t * KD_TREE_U;
    if (k >= tree[tb + KT_ROUND_DARTS]) return;
    uint j = t * K + k;
    uint leaf = ddat[j * 4u];
    bool fake = (ddat[j * 4u + 1u] & KD_D_FAKE) != 0u;
    tree[tb + KT_REJECTED] = tree[tb + KT_REJECTED] + ddat[j * 4u + 2u];
    if (tree[tb + KT_SAMPLE_COUNT] >= tree[tb + KT_SAMPLE_CAP]) {  // unreachable by sizing
        kdHeapPush(t, leaf);
        return;
    }
    uint s = tree[tb + KT_SAMPLE_BASE] + tree[tb + KT_SAMPLE_COUNT];
    tree[tb + KT_SAMPLE_COUNT] = tree[tb + KT_SAMPLE_COUNT] + 1u;
    for (uint d = 0u; d < KD_MAXD; ++d) spos[s * KD_MAXD + d] = dpos[j * KD_MAXD + d];
    if (fake) {
        sflag[s] = 0u;
        for (uint c = 0u; c < 4u; ++c) {
            sval[s * 4u + c] = 0.0f;
            saux[s * 4u + c] = 0.0f;
        }
        tree[tb + KT_FAKES] = tree[tb + KT_FAKES] + 1u;
    } else {
        sflag[s] = KD_S_OWN | KD_S_EVAL | KD_S_NEW;
        kdWriteValue(s, dval[j * 4u], dval[j * 4u + 1u], dval[j * 4u + 2u], daux[j * 4u], daux[j * 4u + 1u],
                     daux[j * 4u + 2u]);
        tree[tb + KT_OWN_DONE] = tree[tb + KT_OWN_DONE] + 1u;
    }
    sout[s] = 0u;
    kdLinkSample(leaf, s);
    if (kdSplit(t, leaf)) {
        uint c0 = nlink[leaf * 4u];
        kdHeapPush(t, c0);
        kdHeapPush(t, c0 + 1u);
    } else {
        kdLeafError(leaf);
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
