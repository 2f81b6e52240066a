// dart.h — anisotropic radius-varying Poisson dart throwing (paper §5.1, §5.3,
// Eq. 2–4; DESIGN.md §4). Shared by GLSL and C++; stage 1 and stage 2 use it.
//
// Invocation mapping: one invocation = one dart slot j = tree·K + k of the
// current round (kdSelect in insert.h filled ddat[j] with its leaf). It reads
// the tree as it was at the start of the round and writes only dpos[j], ddat[j]:
// darts of one round are tested against the tree, not against each other, so
// the result does not depend on the order in which slots run.
//
// One try (the default): stage 2's darts are scrambled Sobol points of their stratum
// (lds.h), stage 1's uniform in leaf ∩ core. Poisson tries (T > 1): candidates are
// uniform in the dart's part of its stratum, keyed (seed, subspace, dart counter + k,
// RNG_DART + try·8 + dim).
// Distance: d² = |Δ|² + (s² - 1)(â·Δ)², Δ in scaled units, s = 1 + min(|a|, a_max)
// with a the leaf's anisotropic vector. Accept at d² >= r² for every sample of
// the dart's generation (generation.h says why the others do not count); after T
// tries the candidate with the largest minimum distance (first one on ties) is taken.
#ifndef KDAR_KDTREE_DART_H
#define KDAR_KDTREE_DART_H

// Squared scaled distance from qa to node n's box, summed dimension by dimension
// and stopped (a partial sum) once it reaches `best`: only "is it below best"
// matters to the caller. Constant trip count (unrolled: no loop iterations).
KDAR_FN PRECISE float kdBoxDist2Below(uint n, float qa[KD_MAXD], float sc[KD_MAXD], float best) {
    PRECISE float b = 0.0f;
    for (uint d = 0u; d < KD_MAXD; ++d) {
        if (d < P.ip.x && b < best) {
            float c = qa[d];
            float lo = nlo[n * KD_MAXD + d], hi = nhi[n * KD_MAXD + d];
            PRECISE float g = 0.0f;
            if (c < lo) g = (lo - c) * sc[d];
            if (c > hi) g = (c - hi) * sc[d];
            b = b + g * g;
        }
    }
    return b;
}

// min(r2, smallest anisotropic d² from (q0,q1) to any sample of start's tree), or any
// value <= lose as soon as the minimum is known to be <= lose (the caller's best
// candidate so far: such a candidate can neither win nor be accepted, so the
// caller's choice and rejection count are the same as with the full minimum).
// Pruning: a subtree whose box is at scaled distance² >= the running minimum
// cannot lower it (d² >= |Δ|², since s² - 1 >= 0); the child on the query's
// side of each split is visited first so the running minimum falls early. The
// search starts at `start` (the dart's leaf, which holds the candidate: box
// distance 0) and then takes the sibling subtree of each ancestor up to the root,
// so the path from the root is never walked down. Every sample is covered once;
// the minimum itself does not depend on the visit order.
KDAR_FN PRECISE float kdMinDist2(uint start, vec4 q0, vec4 q1, float r2, vec4 ah0, vec4 ah1,
                                 float s2m1, float lose, uint genBits) {
    uint D = P.ip.x;
    float qa[KD_MAXD], aa[KD_MAXD], sc[KD_MAXD];  // flat copies: no per-use component select
    for (uint d = 0u; d < KD_MAXD; ++d) {
        qa[d] = kdGet(q0, q1, d);
        aa[d] = kdGet(ah0, ah1, d);
        sc[d] = P.scale[d];
    }
    uint stack[KD_STACK];
    float sdist[KD_STACK];
    uint sp = 1u;
    stack[0] = start;
    sdist[0] = 0.0f;
    PRECISE float best = r2;
    uint up = start;
    while (true) {
        while (sp > 0u) {
            sp = sp - 1u;
            uint n = stack[sp];
            float bn = sdist[sp];
            if (bn >= best) continue;
            if (kdIsLeaf(n)) {
                uint s = nlink[n * 4u + 1u];
                while (s != KD_NONE) {
                    PRECISE float e2 = 0.0f, ad = 0.0f;
                    // Only the dart's own generation spaces it (generation.h).
                    bool far = (sflag[s] & KD_S_GEN_MASK) != genBits;  // partial |Δ|² >= best: skip the rest
                    // Constant trip count: compilers unroll it, so it adds no loop
                    // iterations (lavapipe's 65535-iteration limit, VULKAN-FACTS).
                    for (uint d = 0u; d < KD_MAXD; ++d) {
                        if (d < D && !far) {
                            PRECISE float dd = (qa[d] - spos[s * KD_MAXD + d]) * sc[d];
                            e2 = e2 + dd * dd;
                            ad = ad + aa[d] * dd;
                            far = e2 >= best;
                        }
                    }
                    if (!far) {
                        PRECISE float d2 = e2 + s2m1 * (ad * ad);
                        if (d2 < best) best = d2;
                    }
                    s = snext[s];
                }
                if (best <= lose) return best;
            } else if (sp + 2u <= KD_STACK) {
                // The children differ from n only along the split dimension (the one
                // where c0's hi is n's hi no longer): the child on the query's side has
                // n's box distance exactly (it goes on top), only the other one is
                // computed (kdBoxDist2 term by term, stopped once >= best).
                uint c0 = nlink[n * 4u];
                uint dim = 0u;
                while (dim + 1u < D && nhi[c0 * KD_MAXD + dim] == nhi[n * KD_MAXD + dim]) dim = dim + 1u;
                bool qLeft = qa[dim] < nhi[c0 * KD_MAXD + dim];
                uint nearC = qLeft ? c0 : c0 + 1u;
                uint farC = qLeft ? c0 + 1u : c0;
                PRECISE float bf = kdBoxDist2Below(farC, qa, sc, best);
                stack[sp] = farC;
                sdist[sp] = bf;
                stack[sp + 1u] = nearC;
                sdist[sp + 1u] = bn;
                sp = sp + 2u;
            }
        }
        // Bottom-up: next the sibling subtree of each ancestor of start, to the root.
        uint par = nlink[up * 4u + 3u];
        if (par == KD_NONE) break;
        uint sib = nlink[par * 4u] == up ? up + 1u : nlink[par * 4u];
        PRECISE float bs = kdBoxDist2Below(sib, qa, sc, best);
        stack[0] = sib;
        sdist[0] = bs;
        sp = 1u;
        up = par;
    }
    return best;
}

// Part i of n equal-volume parts of the box (lo, hi): halve n (n1 = n/2 parts on
// the low side) along the longest scaled dimension at the fraction n1/n, go to
// the side holding i, repeat until one part is left. Only + - * /: the same on
// every device; log2(n) steps.
KDAR_FN void kdStratumPart(INOUT(vec4) lo0, INOUT(vec4) lo1, INOUT(vec4) hi0, INOUT(vec4) hi1, uint i, uint n) {
    uint D = P.ip.x;
    for (uint step = 0u; step < 32u && n > 1u; ++step) {
        uint best = 0u;
        float bestExt = -1.0f;
        for (uint d = 0u; d < KD_MAXD; ++d) {
            if (d >= D) continue;
            float ext = (kdGet(hi0, hi1, d) - kdGet(lo0, lo1, d)) * P.scale[d];
            if (ext > bestExt) {
                bestExt = ext;
                best = d;
            }
        }
        uint n1 = n / 2u;
        float lo = kdGet(lo0, lo1, best), hi = kdGet(hi0, hi1, best);
        PRECISE float plane = lo + (hi - lo) * (float(n1) / float(n));
        if (i < n1) {
            kdSet(hi0, hi1, best, plane);
            n = n1;
        } else {
            kdSet(lo0, lo1, best, plane);
            i = i - n1;
            n = n - n1;
        }
    }
}

// Coordinate `dim` of Sobol point `index` (lds.h), as 32 fraction bits: the XOR
// of the direction numbers of its set bits, read from the device's table. The
// bit selects by a mask, not a branch: the index bits are as good as random,
// and a mispredicted branch per bit cost more than the rest of the throw.
KDAR_FN uint kdSobolPoint(uint index, uint dim) {
    uint x = 0u;
    for (uint k = 0u; k < 32u; ++k) {
        if ((index >> k) == 0u) break;
        x = x ^ (ksobol[dim * 32u + k] & (0u - ((index >> k) & 1u)));
    }
    return x;
}

// What a throw of dart slot j starts from: its tree, its leaf (or stratum) and
// the box leaf ∩ the tree's core, the darts planned for the stratum, its RNG
// index and stream.
struct KdDartStart {
    uint t;
    uint tb;
    uint leaf;
    uint planned;
    uint idx;
    uint stream;
    vec4 lo0;
    vec4 lo1;
    vec4 hi0;
    vec4 hi1;
};

// False for a slot its tree left empty this round.
KDAR_FN bool kdDartStart(uint j, OUT(KdDartStart) s) {
    if ((ddat[j * 4u + 1u] & KD_D_VALID) == 0u) return false;
    s.t = j / P.ip.w;
    s.tb = s.t * KD_TREE_U;
    s.leaf = ddat[j * 4u];
    s.planned = ddat[j * 4u + 3u];
    s.idx = tree[s.tb + KT_DART_COUNTER] + (j - s.t * P.ip.w);
    s.stream = tree[s.tb + KT_SUBSPACE];
    s.lo0 = vec4(0.0f);
    s.lo1 = vec4(0.0f);
    s.hi0 = vec4(0.0f);
    s.hi1 = vec4(0.0f);
    // Steered (steer.h): the stratum is a pixel record, its box the pixel's cell ∩ core.
    bool pixel = kdSteered() && s.planned > 0u;
    uvec2 px = pixel ? kdSteerPixel(s.t, s.leaf - tree[s.tb + KT_IMG_BASE]) : uvec2(0u);
    for (uint d = 0u; d < P.ip.x; ++d) {
        float lo, hi;
        if (pixel) {
            kdSteerBounds(s.t, px.x, px.y, d, lo, hi);
        } else {
            lo = max(nlo[s.leaf * KD_MAXD + d], treeF[s.t * KD_TREE_F + d]);
            hi = min(nhi[s.leaf * KD_MAXD + d], treeF[s.t * KD_TREE_F + 8u + d]);
        }
        kdSet(s.lo0, s.lo1, d, lo);
        kdSet(s.hi0, s.hi1, d, hi);
    }
    return true;
}

// Eq. 4: stage 1 spaces UΩ samples over the leaf; stage 2 the darts its plan
// gives the stratum (generation.h), over stratum ∩ core.
// Stage 2 with one try (the default, docs/sampler.md "Darts"): the stratum's
// `planned` darts are its first `planned` Owen-scrambled Sobol points (lds.h),
// this dart point ddat[j].z, the scramble keyed by (subspace, stratum node
// (steered: pixel) within its tree, generation, dimension). Each point alone is uniform in the stratum, so
// the weight vol/n stays unbiased; together they stratify every dimension
// and the pair (x, y) as a (0, m, 2)-net. No radius, no distance search.
// Stage 1 (planned = 0): uniform in the leaf ∩ core. kd_throw_one.comp runs
// this alone (llvmpipe would run the Poisson search's code for every dart).
KDAR_FN void kdThrowOneTry(uint j) {
    KdDartStart s;
    if (!kdDartStart(j, s)) return;
    uint tb = s.tb, leaf = s.leaf, planned = s.planned, idx = s.idx, stream = s.stream;
    vec4 lo0 = s.lo0, lo1 = s.lo1, hi0 = s.hi0, hi1 = s.hi1;
    uint D = P.ip.x;
    uint part = ddat[j * 4u + 2u];
    // The stratum within its tree (its node, steered its pixel in the sub-image):
    // the same in any wave.
    uint local = leaf - tree[tb + (kdSteered() && planned > 0u ? KT_IMG_BASE : KT_NODE_BASE)];
    // The stratum's 7 scramble seeds: two hashes of 4 words each.
    uvec4 sA = uvec4(0u), sB = uvec4(0u);
    if (planned > 0u) {
        // Steered: one sequence per stratum over both generations (steer.h).
        uint key = RNG_LDS + (kdSteered() ? 1u : tree[tb + KT_GEN]) * 8u;
        sA = pcg4d(uvec4(P.ip.y, stream, local, key));
        if (D > 4u) sB = pcg4d(uvec4(P.ip.y, stream, local, key + 1u));  // dimensions 4..6 only
    }
    for (uint d = 0u; d < KD_MAXD; ++d) {
        float c = 0.0f;
        if (d < D) {
            uvec4 sv = d < 4u ? sA : sB;
            uint e = d & 3u;
            uint seedD = e == 0u ? sv.x : (e == 1u ? sv.y : (e == 2u ? sv.z : sv.w));
            float u = planned == 0u ? rngFloat(P.ip.y, stream, idx, RNG_DART + d)
                                    : rngToUnitFloat(kdOwenScramble(kdSobolPoint(part, d), seedD));
            float lo = kdGet(lo0, lo1, d), hi = kdGet(hi0, hi1, d);
            PRECISE float x = lo + u * (hi - lo);
            if (!(x < hi)) x = uintBitsToFloat(floatBitsToUint(hi) - 1u);
            if (x < lo) x = lo;
            c = x;
        }
        dpos[j * KD_MAXD + d] = c;
    }
    ddat[j * 4u + 2u] = 0u;
}

KDAR_FN void kdThrowDart(uint j) {
    if (P.iq.x == 1u) {
        kdThrowOneTry(j);
        return;
    }
    KdDartStart s;
    if (!kdDartStart(j, s)) return;
    uint t = s.t, tb = s.tb, leaf = s.leaf, planned = s.planned, idx = s.idx, stream = s.stream;
    vec4 lo0 = s.lo0, lo1 = s.lo1, hi0 = s.hi0, hi1 = s.hi1;
    uint D = P.ip.x;
    // Poisson tries (T > 1): the stratum is cut into `planned` equal parts and the
    // dart's candidates lie in part ddat[j].z (kdStratumPart): jittered, every part gets one.
    if (planned > 0u) kdStratumPart(lo0, lo1, hi0, hi1, ddat[j * 4u + 2u], planned);
    PRECISE float l2r = planned == 0u ? kdLog2Radius(nstat[leaf * 4u + 2u], float(P.ip.z), D, P.fp.x)
                                      : kdLog2Radius(kdCoreLog2Vol(t, leaf), float(planned), D, P.fp.x);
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
    // Pass 0: accept/reject only (a search stops at the first sample within r).
    // The first accepted try is the dart. Pass 1 (all T tries rejected): the exact
    // minima pick the best candidate. Same dart and count as one full pass.
    PRECISE float best = -1.0f;
    uint rejected = 0u;
    float below = r2 > 0.0f ? uintBitsToFloat(floatBitsToUint(r2) - 1u) : -1.0f;
    bool accepted = false;
    for (uint pass = 0u; pass < 2u && !accepted; ++pass) {
        best = -1.0f;
        rejected = 0u;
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
            PRECISE float m2 =
                kdMinDist2(leaf, c0, c1, r2, ah0, ah1, s2m1, pass == 0u ? below : best, tree[tb + KT_GEN] << KD_S_GEN_SHIFT);
            if (m2 >= r2) {
                accepted = true;
                for (uint d = 0u; d < KD_MAXD; ++d) dpos[j * KD_MAXD + d] = kdGet(c0, c1, d);
                break;
            }
            if (pass == 1u && m2 > best) {
                best = m2;
                for (uint d = 0u; d < KD_MAXD; ++d) dpos[j * KD_MAXD + d] = kdGet(c0, c1, d);
            }
            rejected = rejected + 1u;
        }
    }
    ddat[j * 4u + 2u] = rejected;
}

#endif
