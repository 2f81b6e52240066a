// tree_nodes.h — node geometry, the leaf error of Eq. 5–8 and the per-tree
// leaf heap (paper §5.2; DESIGN.md §4). Shared by GLSL and C++.
//
// Included inside the kernel struct (C++) / after the buffer blocks (GLSL);
// reads the buffers of kdtree_abi.h. Helpers only: each is called by one
// invocation for nodes of its own tree, so results never depend on scheduling.
#ifndef KDAR_KDTREE_TREE_NODES_H
#define KDAR_KDTREE_TREE_NODES_H

KDAR_FN float kdGet(vec4 a, vec4 b, uint d) { return d < 4u ? a[int(d)] : b[int(d - 4u)]; }
KDAR_FN void kdSet(INOUT(vec4) a, INOUT(vec4) b, uint d, float v) {
    if (d < 4u) a[int(d)] = v;
    else b[int(d - 4u)] = v;
}

KDAR_FN bool kdIsLeaf(uint n) { return nlink[n * 4u] == KD_NONE; }

KDAR_FN float kdLuminance(float r, float g, float b) {
    PRECISE float y = (0.2126f * r + 0.7152f * g) + 0.0722f * b;
    return y;
}
KDAR_FN bool kdFinite(float x) { return !isnan(x) && !isinf(x); }
// Pixel column (res = W) or row (res = H) of a unit coordinate: the one rule of
// the splat, the spp count and direct darts (kdPixelSplit cuts leaves to match it).
KDAR_FN uint kdPixelOf(float x, uint res) { return min(uint(x * float(res)), res - 1u); }

// One factor of a box volume in pixel units (x, y in pixels, the other
// dimensions in [0,1)): v times extent [lo, hi) of dimension d, 0 when empty,
// flushed below 2^-100 (no denormals).
KDAR_FN PRECISE float kdPixelVolumeStep(float v, uint d, float lo, float hi) {
    PRECISE float e = hi - lo;
    if (d == 0u) e = e * float(P.ir.x);
    if (d == 1u) e = e * float(P.ir.y);
    PRECISE float r = v * (e > 0.0f ? e : 0.0f);
    return r < 7.88860905e-31f ? 0.0f : r;
}

// log2 of the node's volume in scaled units (sum of per-dimension log2s: no underflow).
KDAR_FN PRECISE float kdNodeLog2Vol(uint n) {
    PRECISE float s = 0.0f;
    for (uint d = 0u; d < P.ip.x; ++d)
        s = s + kdLog2((nhi[n * KD_MAXD + d] - nlo[n * KD_MAXD + d]) * P.scale[d]);
    return s;
}

// Squared scaled distance from point (q0,q1) to node n's box (0 inside).
KDAR_FN PRECISE float kdBoxDist2(uint n, vec4 q0, vec4 q1) {
    PRECISE float s = 0.0f;
    for (uint d = 0u; d < P.ip.x; ++d) {
        float c = kdGet(q0, q1, d);
        float lo = nlo[n * KD_MAXD + d], hi = nhi[n * KD_MAXD + d];
        PRECISE float g = 0.0f;
        if (c < lo) g = (lo - c) * P.scale[d];
        if (c > hi) g = (c - hi) * P.scale[d];
        s = s + g * g;
    }
    return s;
}

// Luminance as the error metric sees it: relative to the image's level (P.fp.w
// is a power of two, so scaling all radiance by 2^k scales every Y here by 2^k
// exactly and leaves every ratio below bit-identical), bounded so sums stay finite.
KDAR_FN float kdErrY(uint s) {
    PRECISE float y = clamp(sval[s * 4u + 3u] * P.fp.w, -1.26765060e30f, 1.26765060e30f);
    return abs(y) < 1.17549435e-38f ? 0.0f : y;  // no denormals (DESIGN.md §5)
}

KDAR_FN bool kdHasValue(uint s) {
    return (sflag[s] & KD_S_EVAL) != 0u && (sflag[s] & KD_S_NONFINITE) == 0u;
}
// An own sample with a value and no removal verdict: reconstructed.
KDAR_FN bool kdSurvives(uint s) {
    return (sflag[s] & (KD_S_OWN | KD_S_EVAL)) == (KD_S_OWN | KD_S_EVAL) && sout[s] == 0u;
}
KDAR_FN uint kdGenOf(uint s) { return (sflag[s] & KD_S_GEN_MASK) >> KD_S_GEN_SHIFT; }
// A value the error metric may use: thrown in a generation before `vis` (generation.h:
// a sample never steers the darts of its own generation).
KDAR_FN bool kdVisible(uint s, uint vis) { return kdHasValue(s) && kdGenOf(s) < vis; }

// Eq. 5–8 for leaf n over the samples visible below generation vis (docs/sampler.md,
// "Error metric"): log2 ε = log2 vol + log2(D / L + floor) + log2 Fx, with
//   f~ = α f̄ + (1-α) f~parent, α = exp(-(vol-φ)²/δ²), δ = φ/2 (the paper's smoothed level);
//   D = mean |Y - f̄| (own mean) for two or more values, |Y - f~parent| for one;
//   L = max(|f~|, |f̄|, KD_LEVEL_FLOOR), Y relative to the image level (kdErrY).
// Fdep = 1 / clamp(CoC radius in pixels, 1, 64), CoC = P.fq.x · |1/focal - mean(1/depth)|
// (a miss has 1/depth = 0; in focus gives 1); Fmot = 1 + min((mean|vx| + mean|vy|) ·
// t extent, 63) (zero velocity gives 1). A leaf without visible values inherits its
// parent's error density: log2 ε = nstat.w + log2 vol.
KDAR_FN void kdLeafError(uint n, uint vis) {
    uint N = 0u;
    PRECISE float sumY = 0.0f, sumInvD = 0.0f, sumVx = 0.0f, sumVy = 0.0f;
    uint s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdVisible(s, vis)) {
            N = N + 1u;
            sumY = sumY + kdErrY(s);
            float dep = saux[s * 4u];
            float inv = dep > 1.0e-20f ? 1.0f / dep : (dep > 0.0f ? 1.0e20f : 0.0f);
            sumInvD = sumInvD + min(inv, 1.0e20f);
            sumVx = sumVx + min(abs(saux[s * 4u + 1u]), 1.0e6f);
            sumVy = sumVy + min(abs(saux[s * 4u + 2u]), 1.0e6f);
        }
        s = snext[s];
    }
    float log2vol = nstat[n * 4u + 2u];
    uint par = nlink[n * 4u + 3u];
    if (N == 0u) {
        nstat[n * 4u] = nstat[n * 4u + 3u] + log2vol;
        if (par != KD_NONE) nstat[n * 4u + 1u] = nstat[par * 4u + 1u];
        return;
    }
    PRECISE float invN = 1.0f / float(N);
    PRECISE float mean = sumY * invN;
    PRECISE float ft = mean;
    PRECISE float ref = mean;
    if (par != KD_NONE) {
        PRECISE float ratio = kdExp2(clamp(log2vol - P.fp.z, -40.0f, 40.0f));  // vol / φ
        PRECISE float q = 2.0f * (ratio - 1.0f);                            // (vol-φ)/δ
        PRECISE float alpha = kdExp2(-KD_INV_LN2 * (q * q));
        ft = nstat[par * 4u + 1u] * (1.0f - alpha) + mean * alpha;
        if (N == 1u) ref = nstat[par * 4u + 1u];
    }
    PRECISE float level = max(max(abs(ft), abs(mean)), KD_LEVEL_FLOOR);
    PRECISE float dev = 0.0f;
    s = nlink[n * 4u + 1u];
    while (s != KD_NONE) {
        if (kdVisible(s, vis)) dev = dev + abs(kdErrY(s) - ref);
        s = snext[s];
    }
    PRECISE float rel = min((dev * invN) / level, 1.0e12f);
    PRECISE float l = log2vol + kdLog2(rel + KD_ERR_FLOOR);
    if ((P.iq.w & KD_FLAG_FDEP) != 0u) {
        PRECISE float coc = abs(1.0f / P.fq.y - sumInvD * invN) * P.fq.x;
        l = l - kdLog2(clamp(coc, 1.0f, 64.0f));
    }
    if ((P.iq.w & KD_FLAG_FMOT) != 0u) {
        uint td = P.iq.z;
        PRECISE float text = nhi[n * KD_MAXD + td] - nlo[n * KD_MAXD + td];
        PRECISE float mot = (sumVx * invN + sumVy * invN) * text;
        l = l + kdLog2(1.0f + min(mot, 63.0f));
    }
    nstat[n * 4u] = l;
    nstat[n * 4u + 1u] = ft;
}

// ---- per-tree max-heap of leaves, keyed by log2 error; ties: lower node index first.
KDAR_FN bool kdHeapAbove(uint a, uint b) {  // a has priority over b
    float ka = heapKey[a], kb = heapKey[b];
    return ka > kb || (ka == kb && heapNode[a] < heapNode[b]);
}
KDAR_FN void kdHeapSwap(uint a, uint b) {
    uint n = heapNode[a];
    heapNode[a] = heapNode[b];
    heapNode[b] = n;
    float k = heapKey[a];
    heapKey[a] = heapKey[b];
    heapKey[b] = k;
}
KDAR_FN void kdHeapPush(uint t, uint node) {
    uint base = tree[t * KD_TREE_U + KT_NODE_BASE];
    uint i = tree[t * KD_TREE_U + KT_HEAP_COUNT];
    if (i >= tree[t * KD_TREE_U + KT_NODE_CAP]) return;  // cannot happen: heap <= leaves
    tree[t * KD_TREE_U + KT_HEAP_COUNT] = i + 1u;
    heapNode[base + i] = node;
    heapKey[base + i] = nstat[node * 4u];
    while (i > 0u) {
        uint p = (i - 1u) / 2u;
        if (!kdHeapAbove(base + i, base + p)) break;
        kdHeapSwap(base + i, base + p);
        i = p;
    }
}
KDAR_FN uint kdHeapPop(uint t) {
    uint base = tree[t * KD_TREE_U + KT_NODE_BASE];
    uint cnt = tree[t * KD_TREE_U + KT_HEAP_COUNT];
    if (cnt == 0u) return KD_NONE;
    uint top = heapNode[base];
    cnt = cnt - 1u;
    tree[t * KD_TREE_U + KT_HEAP_COUNT] = cnt;
    heapNode[base] = heapNode[base + cnt];
    heapKey[base] = heapKey[base + cnt];
    uint i = 0u;
    while (true) {
        uint l = 2u * i + 1u, r = l + 1u, m = i;
        if (l < cnt && kdHeapAbove(base + l, base + m)) m = l;
        if (r < cnt && kdHeapAbove(base + r, base + m)) m = r;
        if (m == i) break;
        kdHeapSwap(base + i, base + m);
        i = m;
    }
    return top;
}

// Stage 1's heap from all leaves of tree t, pushed in node order.
KDAR_FN void kdBuildHeap(uint t) {
    uint tb = t * KD_TREE_U;
    uint base = tree[tb + KT_NODE_BASE];
    tree[tb + KT_HEAP_COUNT] = 0u;
    for (uint i = base; i < base + tree[tb + KT_NODE_COUNT]; ++i)
        if (kdIsLeaf(i)) kdHeapPush(t, i);
}

// Split dimension of internal node n: the one where child 0's box ends early.
KDAR_FN uint kdSplitDim(uint n) {
    uint c0 = nlink[n * 4u];
    uint dim = 0u;
    while (dim + 1u < P.ip.x && nhi[c0 * KD_MAXD + dim] == nhi[n * KD_MAXD + dim]) dim = dim + 1u;
    return dim;
}

// The child of internal node n that holds point (q0, q1).
KDAR_FN uint kdChildToward(uint n, vec4 q0, vec4 q1) {
    uint c0 = nlink[n * 4u];
    uint dim = kdSplitDim(n);
    return kdGet(q0, q1, dim) < nhi[c0 * KD_MAXD + dim] ? c0 : c0 + 1u;
}

// Link sample s into leaf n; counts of n and its ancestors grow by one.
KDAR_FN void kdLinkSample(uint n, uint s) {
    snext[s] = nlink[n * 4u + 1u];
    nlink[n * 4u + 1u] = s;
    uint a = n;
    while (a != KD_NONE) {
        nlink[a * 4u + 2u] = nlink[a * 4u + 2u] + 1u;
        a = nlink[a * 4u + 3u];
    }
}

#endif
