// kd_wave.cpp — buffer allocation for a wave of kd-trees (count → prefix sum →
// scatter) and the byte accounting the memory control uses (DESIGN.md §3 stage 2.4).
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/kdtree/sobol_table.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace kdar::kd {

uint32_t nodeCapacity(uint32_t samples, uint32_t split) {
    uint32_t half = (split + 1u) / 2u;
    if (half < 1u) half = 1u;
    return 2u * ((samples + half - 1u) / half) + 3u;
}

std::size_t treeBytes(uint32_t sampleCap, uint32_t nodeCap, uint32_t K, std::size_t pixels, bool anisotropy) {
    const std::size_t perSample = (8 + 4 + 4) * sizeof(float) + 3 * sizeof(uint32_t);
    const std::size_t perNode = (8 + 8 + (anisotropy ? 8 : 0) + 4) * sizeof(float) + 4 * sizeof(uint32_t);
    // The heap or plan and its scratch (heapNode, heapKey, nplan): one entry per
    // stratum, a leaf or (steered) a pixel; sized for either.
    const std::size_t perStratum = sizeof(float) + 3 * sizeof(uint32_t);
    const std::size_t perDart = (8 + 4 + 4) * sizeof(float) + 4 * sizeof(uint32_t) + 8 * sizeof(float);
    const std::size_t perPixel = (KD_IMG_WORDS + 1) * sizeof(uint32_t);
    const std::size_t perTree = KD_TREE_U * sizeof(uint32_t) + KD_TREE_F * sizeof(float);
    return perSample * sampleCap + perNode * nodeCap + perStratum * std::max<std::size_t>(nodeCap, pixels) +
           perDart * K + perPixel * pixels + perTree;
}

WaveCounts countsOf(const TreeSpec& spec) {
    return {1, spec.sampleCap, spec.nodeCap, std::size_t(spec.pw) * spec.ph};
}

std::size_t largestBufferBytes(const WaveCounts& c, uint32_t K) {
    std::size_t b = c.samples * KD_MAXD * sizeof(float);                   // spos
    b = std::max(b, c.nodes * KD_MAXD * sizeof(float));                    // nlo, nhi, naniso
    b = std::max(b, c.trees * K * KD_MAXD * sizeof(float));                // dpos
    b = std::max(b, c.pixels * KD_IMG_WORDS * sizeof(uint32_t));           // simg
    b = std::max(b, c.trees * std::size_t(KD_TREE_U) * sizeof(uint32_t));  // tree
    return b;
}

void Wave::allocate(const KdParams& p, const std::vector<TreeSpec>& trees) {
    // Steered strata are pixel records, not nodes (steer.h): only the direct
    // darts' one-try path handles them (the Poisson tries and the stored insert
    // would read a node there). The host sets them so (kd_config.h).
    if ((p.iq.w & KD_FLAG_STEER) != 0u && ((p.iq.w & KD_FLAG_DIRECT) == 0u || p.iq.x != 1u || p.ir.w != 2u))
        throw std::invalid_argument("kd wave: KD_FLAG_STEER needs KD_FLAG_DIRECT, one try and two generations");
    params = p;
    specs = trees;
    const uint32_t T = uint32_t(trees.size()), K = p.ip.w;
    std::vector<uint32_t> sBase(T + 1, 0), nBase(T + 1, 0), iBase(T + 1, 0);
    for (uint32_t t = 0; t < T; ++t) {  // prefix sums of the counts
        sBase[t + 1] = sBase[t] + trees[t].sampleCap;
        nBase[t + 1] = nBase[t] + trees[t].nodeCap;
        iBase[t + 1] = iBase[t] + trees[t].pw * trees[t].ph;
    }
    const size_t S = sBase[T], N = nBase[T], I = iBase[T];
    spos.assign(S * KD_MAXD, 0.0f);
    sval.assign(S * 4, 0.0f);
    saux.assign(S * 4, 0.0f);
    sflag.assign(S, 0u);
    snext.assign(S, KD_NONE);
    sout.assign(S, 0u);
    nlo.assign(N * KD_MAXD, 0.0f);
    nhi.assign(N * KD_MAXD, 0.0f);
    naniso.assign((p.iq.x > 1u ? N : 1u) * KD_MAXD, 0.0f);  // vectors for Poisson tries only
    nstat.assign(N * 4, 0.0f);
    nlink.assign(N * 4, KD_NONE);
    // The plan's arrays: a stratum per leaf (at the node base) or per pixel
    // (steered, at the pixel records' base: generation.h kdPlanBase).
    const size_t strata = std::max(N, I);
    heapNode.assign(strata, 0u);
    heapKey.assign(strata, 0.0f);
    tree.assign(size_t(T) * KD_TREE_U, 0u);
    treeF.assign(size_t(T) * KD_TREE_F, 0.0f);
    dpos.assign(size_t(T) * K * KD_MAXD, 0.0f);
    ddat.assign(size_t(T) * K * 4, 0u);
    dval.assign(size_t(T) * K * 4, 0.0f);
    daux.assign(size_t(T) * K * 4, 0.0f);
    simg.assign(I * KD_IMG_WORDS, 0u);
    const uint32_t noError = floatBitsToUint(KD_LOG2_ZERO);  // until a steered generation 2 is planned (steer.h)
    for (size_t r = 0; r < I; ++r) simg[r * KD_IMG_WORDS + KD_IMG_STEER] = noError;
    sspp.assign(I, 0u);
    nplan.assign(strata * 2, 0u);
    for (uint32_t t = 0; t < T; ++t) {  // scatter the descriptors
        const TreeSpec& sp = trees[t];
        uint32_t* d = &tree[size_t(t) * KD_TREE_U];
        d[KT_NODE_BASE] = nBase[t];
        d[KT_SAMPLE_BASE] = sBase[t];
        d[KT_NODE_CAP] = sp.nodeCap;
        d[KT_SAMPLE_CAP] = sp.sampleCap;
        d[KT_NODE_COUNT] = 1;
        d[KT_BUDGET] = sp.budget;
        d[KT_SUBSPACE] = sp.subspace;
        d[KT_IMG_BASE] = iBase[t];
        d[KT_PX0] = sp.px0;
        d[KT_PY0] = sp.py0;
        d[KT_PW] = sp.pw;
        d[KT_PH] = sp.ph;
        // Generations (generation.h): stage 1 (G = 0) throws generation 0 and sees
        // every value; a stage-2 tree sees its stage-1 samples (generation 0) and
        // plans generation 1 after its build.
        d[KT_HASH] = KD_FNV_BASIS;  // KD_FLAG_DIRECT's hashes of the darts (insert.h)
        d[KT_PHASH] = KD_FNV_BASIS;
        d[KT_GEN] = 0;
        d[KT_VIS] = p.ir.w == 0 ? KD_NONE : 1u;
        d[KT_GEN_END] = p.ir.w == 0 ? sp.budget : 0u;
        for (int k = 0; k < 8; ++k) {
            treeF[size_t(t) * KD_TREE_F + k] = sp.coreLo[k];
            treeF[size_t(t) * KD_TREE_F + 8 + k] = sp.coreHi[k];
            nlo[size_t(nBase[t]) * KD_MAXD + k] = sp.rootLo[k];
            nhi[size_t(nBase[t]) * KD_MAXD + k] = sp.rootHi[k];
        }
    }
}

uint32_t Wave::addSample(uint32_t t, const float* pos, uint32_t flags) {
    uint32_t* d = &tree[size_t(t) * KD_TREE_U];
    uint32_t s = d[KT_SAMPLE_BASE] + d[KT_SAMPLE_COUNT]++;
    for (uint32_t k = 0; k < params.ip.x; ++k) spos[size_t(s) * KD_MAXD + k] = pos[k];
    sflag[s] = flags;
    return s;
}

Kernels Wave::kernels() {
    Kernels k{};
    k.P = params;
    k.spos = spos.data();
    k.sval = sval.data();
    k.saux = saux.data();
    k.sflag = sflag.data();
    k.snext = snext.data();
    k.sout = sout.data();
    k.nlo = nlo.data();
    k.nhi = nhi.data();
    k.naniso = naniso.data();
    k.nstat = nstat.data();
    k.nlink = nlink.data();
    k.heapNode = heapNode.data();
    k.heapKey = heapKey.data();
    k.tree = tree.data();
    k.treeF = treeF.data();
    k.dpos = dpos.data();
    k.ddat = ddat.data();
    k.dval = dval.data();
    k.daux = daux.data();
    k.simg = simg.data();
    k.sspp = sspp.data();
    k.nplan = nplan.data();
    k.ksobol = sobolDirections();
    return k;
}

std::vector<WaveArray> Wave::arrays() {
    auto f = [](const char* n, uint32_t b, uint32_t stride, WaveVector<float>& v) {
        return WaveArray{n, b, ElemType::F32, stride, v.data(), v.size()};
    };
    auto u = [](const char* n, uint32_t b, uint32_t stride, WaveVector<uint32_t>& v) {
        return WaveArray{n, b, ElemType::U32, stride, v.data(), v.size()};
    };
    std::vector<WaveArray> a = {
        f("spos", KD_B_SPOS, KD_MAXD, spos),        f("sval", KD_B_SVAL, 4, sval),
        f("saux", KD_B_SAUX, 4, saux),              u("sflag", KD_B_SFLAG, 1, sflag),
        u("snext", KD_B_SNEXT, 1, snext),           u("sout", KD_B_SOUT, 1, sout),
        f("nlo", KD_B_NLO, KD_MAXD, nlo),           f("nhi", KD_B_NHI, KD_MAXD, nhi),
        f("naniso", KD_B_NANISO, KD_MAXD, naniso),  f("nstat", KD_B_NSTAT, 4, nstat),
        u("nlink", KD_B_NLINK, 4, nlink),           u("heapNode", KD_B_HEAPNODE, 1, heapNode),
        f("heapKey", KD_B_HEAPKEY, 1, heapKey),     u("tree", KD_B_TREE, KD_TREE_U, tree),
        f("treeF", KD_B_TREEF, KD_TREE_F, treeF),   f("dpos", KD_B_DPOS, KD_MAXD, dpos),
        u("ddat", KD_B_DDAT, 4, ddat),              f("dval", KD_B_DVAL, 4, dval),
        f("daux", KD_B_DAUX, 4, daux),
        u("simg", KD_B_SIMG, KD_IMG_WORDS, simg), u("sspp", KD_B_SSPP, 1, sspp),
        u("nplan", KD_B_NPLAN, 2, nplan),
    };
    for (uint32_t i = 0; i < a.size(); ++i)
        if (a[i].binding != i) std::abort();  // the table above is in binding order
    return a;
}

std::size_t Wave::bytes() const {
    std::size_t b = 0;
    for (const TreeSpec& s : specs)
        b += treeBytes(s.sampleCap, s.nodeCap, params.ip.w, size_t(s.pw) * s.ph, params.iq.x > 1u);
    return b;
}

}  // namespace kdar::kd
