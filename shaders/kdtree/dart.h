// dart.h — anisotropic radius-varying Poisson dart throwing (paper §5.1, §5.3,
// Eq. 2–4; DESIGN.md §4). Shared by GLSL and C++; stage 1 and stage 2 use it.
//
// Invocation mapping: one invocation = one dart slot j = tree·K + k of the
// current round (kdSelect in insert.h filled ddat[j] with its leaf). It reads
// the tree as it was at the start of the round and writes only dpos[j], ddat[j]:
// darts of one round are tested against the tree, not against each other, so
// the result does not depend on the order in which slots run.
//
// Candidates are uniform in the leaf box (in leaf ∩ core once the tree's fake
// cap is reached), keyed (seed, subspace, dart counter + k, RNG_DART + try·8 + dim).
// Distance: d² = |Δ|² + (s² - 1)(â·Δ)², Δ in scaled units, s = 1 + min(|a|, a_max)
// with a the leaf's anisotropic vector. Accept at d² >= r² for every sample
// (fakes and borrowed samples included); after T tries the candidate with the
// largest minimum distance (first one on ties) is taken.
#ifndef KDAR_KDTREE_DART_H
#define KDAR_KDTREE_DART_H

// min(r2, smallest anisotropic d² from (q0,q1) to any sample of tree t).
KDAR_FN PRECISE float kdMinDist2(uint t, vec4 q0, vec4 q1, float r2, vec4 ah0, vec4 ah1,
                                 float s2m1) {
    uint stack[KD_STACK];
    uint sp = 1u;
    stack[0] = tree[t * KD_TREE_U + KT_NODE_BASE];
    PRECISE float best = r2;
    uint D = P.ip.x;
    while (sp > 0u) {
        sp = sp - 1u;
        uint n = stack[sp];
        if (kdBoxDist2(n, q0, q1) >= best) continue;
        if (kdIsLeaf(n)) {
            uint s = nlink[n * 4u + 1u];
            while (s != KD_NONE) {
                PRECISE float e2 = 0.0f, ad = 0.0f;
                for (uint d = 0u; d < D; ++d) {
                    PRECISE float dd = (kdGet(q0, q1, d) - spos[s * KD_MAXD + d]) * P.scale[d];
                    e2 = e2 + dd * dd;
                    ad = ad + kdGet(ah0, ah1, d) * dd;
                }
                PRECISE float d2 = e2 + s2m1 * (ad * ad);
                if (d2 < best) best = d2;
                s = snext[s];
            }
        } else if (sp + 2u <= KD_STACK) {
            uint c0 = nlink[n * 4u];
            stack[sp] = c0 + 1u;
            stack[sp + 1u] = c0;
            sp = sp + 2u;
        }
    }
    return best;
}

KDAR_FN void kdThrowDart(uint j) {
    uint K = P.ip.w;
    uint t = j / K;
    uint k = j - t * K;
    uint tb = t * KD_TREE_U;
    if ((ddat[j * 4u + 1u] & KD_D_VALID) == 0u) return;
    uint leaf = ddat[j * 4u];
    uint D = P.ip.x;
    bool capped = tree[tb + KT_FAKES] >= tree[tb + KT_FAKE_CAP];
    vec4 lo0 = vec4(0.0f), lo1 = vec4(0.0f), hi0 = vec4(0.0f), hi1 = vec4(0.0f);
    for (uint d = 0u; d < D; ++d) {
        float lo = nlo[leaf * KD_MAXD + d], hi = nhi[leaf * KD_MAXD + d];
        if (capped) {
            lo = max(lo, treeF[t * KD_TREE_F + d]);
            hi = min(hi, treeF[t * KD_TREE_F + 8u + d]);
        }
        kdSet(lo0, lo1, d, lo);
        kdSet(hi0, hi1, d, hi);
    }
    PRECISE float l2r = kdLog2Radius(nstat[leaf * 4u + 2u], float(P.ip.z), D, P.fp.x);
    PRECISE float r2 = kdExp2(2.0f * l2r);
    vec4 a0 = vec4(0.0f), a1 = vec4(0.0f);
    PRECISE float alen2 = 0.0f;
    for (uint d = 0u; d < D; ++d) {
        float a = naniso[leaf * KD_MAXD + d];
        alen2 = alen2 + a * a;
        kdSet(a0, a1, d, a);
    }
    PRECISE float s2m1 = 0.0f;
    vec4 ah0 = vec4(0.0f), ah1 = vec4(0.0f);
    if (alen2 > 1.0e-12f) {
        PRECISE float alen = sqrt(alen2);
        PRECISE float sa = 1.0f + min(alen, P.fp.y);
        s2m1 = sa * sa - 1.0f;
        for (uint d = 0u; d < D; ++d) kdSet(ah0, ah1, d, kdGet(a0, a1, d) / alen);
    }
    uint idx = tree[tb + KT_DART_COUNTER] + k;
    uint stream = tree[tb + KT_SUBSPACE];
    PRECISE float best = -1.0f;
    uint rejected = 0u;
    for (uint tr = 0u; tr < P.iq.x; ++tr) {
        vec4 c0 = vec4(0.0f), c1 = vec4(0.0f);
        for (uint d = 0u; d < D; ++d) {
            float u = rngFloat(P.ip.y, stream, idx, RNG_DART + tr * 8u + d);
            float lo = kdGet(lo0, lo1, d), hi = kdGet(hi0, hi1, d);
            PRECISE float c = lo + u * (hi - lo);
            if (!(c < hi)) c = uintBitsToFloat(floatBitsToUint(hi) - 1u);
            if (c < lo) c = lo;
            kdSet(c0, c1, d, c);
        }
        PRECISE float m2 = kdMinDist2(t, c0, c1, r2, ah0, ah1, s2m1);
        if (m2 > best) {
            best = m2;
            for (uint d = 0u; d < KD_MAXD; ++d) dpos[j * KD_MAXD + d] = kdGet(c0, c1, d);
        }
        if (m2 >= r2) break;
        rejected = rejected + 1u;
    }
    vec4 p0 = vec4(0.0f), p1 = vec4(0.0f);
    for (uint d = 0u; d < D; ++d) kdSet(p0, p1, d, dpos[j * KD_MAXD + d]);
    bool fake = !kdInCore(t, p0, p1);
    ddat[j * 4u + 1u] = KD_D_VALID | (fake ? KD_D_FAKE : 0u);
    ddat[j * 4u + 2u] = rejected;
}

#endif
