// kd_dart_test.cpp — where stage 2 puts a stratum's darts (shaders/kdtree/dart.h,
// kdThrowDart with one try; shaders/lds.h; docs/sampler.md "Darts"), against
// what the placement is defined to give: the n darts of a stratum are its n
// first Owen-scrambled Sobol points, so every dimension is stratified into n
// equal intervals and (x, y) is a (0, m, 2)-net for n = 2^m; each dart alone is
// uniform over the stratum (what makes the weight vol/n unbiased); the
// scramble is keyed by subspace, stratum and generation. And where the darts
// go: with one generation, the density estimator and no kNN (KD_FLAG_DIRECT)
// straight to their pixels, never into the tree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include "cpu_reference/kdtree/kd_wave.h"

using namespace kdar::kd;

namespace {

KdParams params(uint32_t D) {
    KdParams p{};
    p.ip = uvec4(D, 5u, 8u, 1u);  // seed 5, one dart slot
    p.iq = uvec4(1u, 0u, KD_NONE, 0u);  // one try
    p.ir = uvec4(1u, 1u, 0u, 1u);
    p.fp = vec4(0.6f, 3.0f, 4.0f, 1.0f);
    p.fq = vec4(0.0f, 1.0f, 8.0f, 0.75f);
    for (int d = 0; d < 8; ++d) p.scale[d] = 1.0f;
    return p;
}

// A one-node tree over the box (lo, hi): its root is the stratum.
struct Stratum {
    Wave w;
    Stratum(const KdParams& p, const float* lo, const float* hi, uint32_t subspace, uint32_t generation) {
        TreeSpec sp;
        sp.subspace = subspace;
        sp.sampleCap = 1;
        sp.nodeCap = 4;
        for (int d = 0; d < 8; ++d) {
            sp.rootLo[d] = sp.coreLo[d] = lo[d];
            sp.rootHi[d] = sp.coreHi[d] = hi[d];
        }
        sp.pw = sp.ph = 1;
        w.allocate(p, {sp});
        w.nlink[0] = KD_NONE;
        w.nlink[1] = KD_NONE;
        w.nlink[3] = KD_NONE;
        w.tree[KT_GEN] = generation;
    }
    // The positions of the stratum's n planned darts, in the box's unit coordinates.
    std::vector<std::vector<double>> darts(uint32_t n, const float* lo, const float* hi) {
        Kernels k = w.kernels();
        const uint32_t D = w.params.ip.x;
        std::vector<std::vector<double>> out;
        for (uint32_t i = 0; i < n; ++i) {
            w.ddat[0] = 0u;  // the stratum node
            w.ddat[1] = KD_D_VALID;
            w.ddat[2] = i;   // its part
            w.ddat[3] = n;   // darts planned for it
            k.kdThrowDart(0u);
            w.tree[KT_DART_COUNTER] += 1u;
            std::vector<double> u(D);
            for (uint32_t d = 0; d < D; ++d) {
                const float x = w.dpos[d];
                EXPECT_GE(x, lo[d]);
                EXPECT_LT(x, hi[d]);
                u[d] = (double(x) - lo[d]) / (double(hi[d]) - lo[d]);
            }
            out.push_back(u);
        }
        return out;
    }
};

// One point in each of the n intervals [k/n, (k+1)/n) of coordinate d.
bool stratified(const std::vector<std::vector<double>>& pts, uint32_t d) {
    std::set<long> cells;
    for (const auto& p : pts) cells.insert(long(std::floor(p[d] * double(pts.size()))));
    return cells.size() == pts.size();
}

// Every elementary interval of (x, y) of area 1/n (2^a by 2^(m-a) cells) holds one point.
bool xyNet(const std::vector<std::vector<double>>& pts, uint32_t m) {
    for (uint32_t a = 0; a <= m; ++a) {
        std::set<std::pair<long, long>> cells;
        for (const auto& p : pts)
            cells.insert({long(std::floor(p[0] * double(1u << a))), long(std::floor(p[1] * double(1u << (m - a))))});
        if (cells.size() != pts.size()) return false;
    }
    return true;
}

}  // namespace

TEST(KdDarts, AStratumsDartsStratifyEveryDimensionAndFormAnXYNet) {
    const uint32_t D = 7;
    // The unit cube and a box with power-of-two edges (exact mapping into it).
    const float cubeLo[8] = {}, cubeHi[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    const float boxLo[8] = {0.25f, 0.5f, 0.0f, 0.125f, 0.5f, 0.75f, 0.0f, 0.0f};
    const float boxHi[8] = {0.5f, 0.625f, 0.5f, 0.25f, 1.0f, 1.0f, 0.0625f, 1.0f};
    for (const auto& [lo, hi] : {std::pair{cubeLo, cubeHi}, std::pair{boxLo, boxHi}})
        for (uint32_t subspace : {0u, 3u, 977u})
            for (uint32_t m = 1; m <= 7; ++m) {
                Stratum s(params(D), lo, hi, subspace, 1u);
                const auto pts = s.darts(1u << m, lo, hi);
                for (uint32_t d = 0; d < D; ++d)
                    EXPECT_TRUE(stratified(pts, d)) << "dimension " << d << ", n = " << (1u << m) << ", subspace " << subspace;
                EXPECT_TRUE(xyNet(pts, m)) << "n = " << (1u << m) << ", subspace " << subspace;
            }
}

TEST(KdDarts, EveryDartAloneIsUniformOverItsStratum) {
    // Dart i of 8, over 4096 strata (subspaces): each coordinate's histogram
    // in 16 bins is uniform (chi-square, 15 degrees of freedom, p ≈ 1e-4 bound).
    const uint32_t D = 4, strata = 4096, bins = 16;
    const float lo[8] = {}, hi[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    for (uint32_t i : {0u, 5u}) {
        std::vector<std::vector<double>> count(D, std::vector<double>(bins, 0.0));
        for (uint32_t sub = 0; sub < strata; ++sub) {
            Stratum s(params(D), lo, hi, sub, 1u);
            const auto pts = s.darts(8, lo, hi);
            for (uint32_t d = 0; d < D; ++d) count[d][size_t(pts[i][d] * bins)] += 1.0;
        }
        for (uint32_t d = 0; d < D; ++d) {
            const double expect = double(strata) / bins;
            double chi2 = 0.0;
            for (double c : count[d]) chi2 += (c - expect) * (c - expect) / expect;
            EXPECT_LT(chi2, 42.6) << "dart " << i << ", dimension " << d;
        }
    }
}

TEST(KdDarts, TheScrambleIsKeyedBySubspaceStratumAndGeneration) {
    const uint32_t D = 3;
    const float lo[8] = {}, hi[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    auto first = [&](uint32_t subspace, uint32_t generation) {
        Stratum s(params(D), lo, hi, subspace, generation);
        return s.darts(4, lo, hi);
    };
    EXPECT_EQ(first(2, 1), first(2, 1)) << "the same stratum gives the same darts";
    EXPECT_NE(first(2, 1), first(3, 1)) << "another subspace";
    EXPECT_NE(first(2, 1), first(2, 2)) << "another generation";
}

TEST(KdDarts, DirectDartsGoToTheirPixelsAndNotIntoTheTree) {
    // A 2 × 2-pixel tree over [0,1)^3 with a budget of 64 darts and leaves of at
    // most 8: the build cuts it into its 4 pixels (7 nodes). Stored darts split
    // those leaves; direct ones add exactly their weight, v·w and a count to their
    // pixel's record and leave the tree and the sample arrays as built.
    for (bool keep : {true, false}) {
        KdParams p = params(3);
        p.ip = uvec4(3u, 5u, 8u, 16u);  // seed 5, u2 = 8, K = 16
        p.ir = uvec4(2u, 2u, 0u, keep ? 1u : 4u);
        p.scale[0] = p.scale[1] = 2.0f;
        if (keep) p.iq.w |= KD_FLAG_DIRECT;
        TreeSpec sp;
        sp.budget = 64;
        sp.sampleCap = 64 + 16;
        sp.nodeCap = 256;
        for (int d = 0; d < 8; ++d) sp.rootHi[d] = sp.coreHi[d] = 1.0f;
        sp.pw = sp.ph = 2;
        Wave w;
        w.allocate(p, {sp});
        buildAll(w);
        const uint32_t built = w.field(0, KT_NODE_COUNT);
        EXPECT_EQ(built, 7u) << "the pixel cuts of a 2 x 2 image";
        runRounds(w, [](const float*, std::size_t n, float* out, bool) {
            for (std::size_t i = 0; i < n * 8; ++i) out[i] = (i % 8) < 3 ? 0.5f : 0.0f;
        });
        EXPECT_EQ(w.field(0, KT_OWN_DONE), 64u);
        if (!keep) {
            EXPECT_GT(w.field(0, KT_NODE_COUNT), built) << "16 darts per pixel split leaves of 8";
            EXPECT_EQ(w.field(0, KT_SAMPLE_COUNT), 64u);
            continue;
        }
        EXPECT_EQ(w.field(0, KT_NODE_COUNT), built) << "no dart in the tree";
        EXPECT_EQ(w.field(0, KT_SAMPLE_COUNT), 0u) << "no dart stored";
        EXPECT_NE(w.field(0, KT_HASH), KD_FNV_BASIS) << "the darts are hashed";
        // Each pixel: 16 darts (the plan gives the 4 equal strata 16 each) of value
        // 0.5 whose weights are its volume, 1 pixel: Σw = 1 and Σ v·w = 0.5.
        for (uint32_t p = 0; p < 4; ++p) {
            EXPECT_EQ(w.sspp[p], 16u) << "pixel " << p;
            const uint32_t* rec = &w.simg[size_t(p) * KD_IMG_WORDS];
            float m;
            std::memcpy(&m, &rec[2 * KD_ACC_DEN], 4);
            EXPECT_NEAR(std::ldexp(double(m), int32_t(rec[2 * KD_ACC_DEN + 1])), 1.0, 1e-6) << "pixel " << p;
            std::memcpy(&m, &rec[2 * KD_ACC_NUM], 4);
            EXPECT_NEAR(std::ldexp(double(m), int32_t(rec[2 * KD_ACC_NUM + 1])), 0.5, 1e-6) << "pixel " << p;
        }
    }
}
