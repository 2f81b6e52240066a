// noise.h — kNN noise removal (paper §6.1; DESIGN.md reconstruction 2).
// Shared by GLSL and C++.
//
// Invocation mapping: one invocation = one sample s of tree t. It reads
// positions, values and flags (never another invocation's verdict) and writes
// only sout[s], so the verdicts do not depend on scheduling.
//
// Group: the k nearest samples with values (own or borrowed, finite, scaled
// Euclidean distance, ties by sample index) of an own sample s, the leader.
// m = mean Y of the neighbours, mad = mean |Y - m| over the neighbours. The
// leader is removed (sout = 1) when |Y_s - m| > tau · mad + 1e-3 |m| + 1e-5.
// The statistics exclude the leader: with the leader included the ratio is
// bounded by (k+1)/2, so tau = 8 could never fire for k = 8. The absolute and
// relative floor keep constant regions intact. NaN/Inf samples: sout = 2.
//
// Approximate kNN (bounded search): the traversal is depth first, nearer child
// first, so it reaches the leader's own leaf first and then the nearest sibling
// subtrees; it stops after P.ir.z leaves once k neighbours are found (P.ir.z = 0:
// exact search). In D = 7 the exact search visits hundreds of leaves per sample
// (the k-ball is wide in the unscaled dims); the group only has to be local.
// The visit order is a fixed function of the tree, so verdicts stay deterministic.
#ifndef KDAR_KDTREE_NOISE_H
#define KDAR_KDTREE_NOISE_H

KDAR_FN void kdNoise(uint t, uint s) {
    sout[s] = 0u;
    uint f = sflag[s];
    if ((f & (KD_S_OWN | KD_S_EVAL)) != (KD_S_OWN | KD_S_EVAL)) return;
    if ((f & KD_S_DIRECT) != 0u) return;  // already in its pixel (insert.h kdInsertDirect): no verdict
    if ((f & KD_S_NONFINITE) != 0u) {
        sout[s] = 2u;
        return;
    }
    uint k = min(P.iq.y, KD_KNN_MAX);
    if (k == 0u) return;
    uint D = P.ip.x;
    vec4 q0 = vec4(0.0f), q1 = vec4(0.0f);
    for (uint d = 0u; d < D; ++d) kdSet(q0, q1, d, spos[s * KD_MAXD + d]);
    float bd[KD_KNN_MAX];
    uint bi[KD_KNN_MAX];
    uint found = 0u;
    uint stack[KD_STACK];
    uint sp = 1u;
    stack[0] = tree[t * KD_TREE_U + KT_NODE_BASE];
    uint leaves = 0u;
    uint maxLeaves = P.ir.z;
    while (sp > 0u) {
        if (maxLeaves != 0u && leaves >= maxLeaves && found == k) break;
        sp = sp - 1u;
        uint n = stack[sp];
        if (found == k && kdBoxDist2(n, q0, q1) > bd[k - 1u]) continue;
        if (kdIsLeaf(n)) {
            leaves = leaves + 1u;
            uint o = nlink[n * 4u + 1u];
            while (o != KD_NONE) {
                if (o != s && kdHasValue(o)) {
                    PRECISE float d2 = 0.0f;
                    for (uint d = 0u; d < D; ++d) {
                        PRECISE float dd = (kdGet(q0, q1, d) - spos[o * KD_MAXD + d]) * P.scale[d];
                        d2 = d2 + dd * dd;
                    }
                    if (found < k || d2 < bd[k - 1u] || (d2 == bd[k - 1u] && o < bi[k - 1u])) {
                        uint i = found < k ? found : k - 1u;
                        while (i > 0u && (d2 < bd[i - 1u] || (d2 == bd[i - 1u] && o < bi[i - 1u]))) {
                            bd[i] = bd[i - 1u];
                            bi[i] = bi[i - 1u];
                            i = i - 1u;
                        }
                        bd[i] = d2;
                        bi[i] = o;
                        if (found < k) found = found + 1u;
                    }
                }
                o = snext[o];
            }
        } else if (sp + 2u <= KD_STACK) {  // nearer child on top: tight bound early
            uint c0 = nlink[n * 4u];  // the child on the leader's side of the split is nearer
            uint dim = 0u;
            while (dim + 1u < D && nhi[c0 * KD_MAXD + dim] == nhi[n * KD_MAXD + dim]) dim = dim + 1u;
            bool firstNear = kdGet(q0, q1, dim) < nhi[c0 * KD_MAXD + dim];
            stack[sp] = firstNear ? c0 + 1u : c0;
            stack[sp + 1u] = firstNear ? c0 : c0 + 1u;
            sp = sp + 2u;
        }
    }
    if (found < 2u) return;
    PRECISE float sum = 0.0f;
    for (uint i = 0u; i < found; ++i) sum = sum + sval[bi[i] * 4u + 3u];
    PRECISE float m = sum / float(found);
    PRECISE float mad = 0.0f;
    for (uint i = 0u; i < found; ++i) mad = mad + abs(sval[bi[i] * 4u + 3u] - m);
    mad = mad / float(found);
    PRECISE float dev = abs(sval[s * 4u + 3u] - m);
    if (dev > P.fq.z * mad + 1.0e-3f * abs(m) + 1.0e-5f) sout[s] = 1u;
}

#endif
