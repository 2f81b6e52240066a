// kdtree_metric_test.cpp — the error metric of the kd-tree kernels (tree_nodes.h,
// kdLeafError; docs/sampler.md "Error metric") on hand-made leaves, against what
// each term is defined to do: F_dep from the circle of confusion in pixels, the
// anisotropy from error densities, the level scale, the deviation about the
// leaf's mean, and the borrowed samples of the border extension.
#include <gtest/gtest.h>

#include <cmath>

#include "cpu_reference/kdtree/kd_wave.h"

using namespace kdar::kd;

namespace {

KdParams params(uint32_t D) {
    KdParams p{};
    p.ip = uvec4(D, 1u, 8u, 1u);
    p.iq = uvec4(1u, 0u, KD_NONE, 0u);
    p.ir = uvec4(16u, 16u, 0u, 4u);
    p.fp = vec4(0.6f, 3.0f, 4.0f, 1.0f);
    p.fq = vec4(0.0f, 1.0f, 8.0f, 0.75f);
    for (int d = 0; d < 8; ++d) p.scale[d] = 1.0f;
    p.scale[0] = p.scale[1] = 16.0f;
    return p;
}

// One leaf holding the given samples (value, depth): the root, or (parentLevel
// > 0) node 1 under a root whose smoothed level f~ is parentLevel.
struct OneLeaf {
    Wave w;
    uint32_t n = 0;
    OneLeaf(const KdParams& p, const std::vector<std::array<float, 2>>& samples, uint32_t vis = KD_NONE,
            float parentLevel = 0.0f) {
        TreeSpec sp;
        sp.sampleCap = uint32_t(samples.size()) + 1;
        sp.nodeCap = 64;
        for (int d = 0; d < 8; ++d) sp.rootHi[d] = sp.coreHi[d] = 1.0f;
        sp.pw = sp.ph = 1;
        w.allocate(p, {sp});
        Kernels k = w.kernels();
        w.nlink[0] = KD_NONE;
        w.nlink[2] = 0;
        w.nlink[3] = KD_NONE;
        if (parentLevel > 0.0f) {  // root → children 1, 2; the samples go to 1
            n = 1;
            w.nlink[0] = 1;
            for (uint32_t c = 1; c <= 2; ++c) {
                w.nlink[c * 4] = KD_NONE;
                w.nlink[c * 4 + 1] = KD_NONE;
                w.nlink[c * 4 + 2] = 0;
                w.nlink[c * 4 + 3] = 0;
                for (int d = 0; d < 8; ++d) w.nhi[c * KD_MAXD + d] = 1.0f;
            }
            w.nhi[1 * KD_MAXD + 0] = 0.5f;
            w.nlo[2 * KD_MAXD + 0] = 0.5f;
            w.nstat[1] = parentLevel;
        }
        for (size_t i = 0; i < samples.size(); ++i) {
            float pos[8] = {0.1f + 0.01f * float(i), 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
            uint32_t s = w.addSample(0, pos, KD_S_OWN | KD_S_EVAL);
            k.kdWriteValue(s, samples[i][0], samples[i][0], samples[i][0], samples[i][1], 0.0f, 0.0f);
            k.kdLinkSample(n, s);
        }
        w.nstat[n * 4 + 2] = k.kdNodeLog2Vol(n);
        k.kdLeafError(n, vis);
    }
    float log2Error() const { return w.nstat[n * 4]; }
};

}  // namespace

TEST(KdMetric, DepthFactorFollowsTheCircleOfConfusionInPixels) {
    // Focus at 4, lens radius 0.05, 200 px per unit tangent: CoC radius in pixels =
    // 0.05 · 200 · |1/4 − 1/depth| = 10 · |0.25 − 1/depth|.
    KdParams p = params(4);
    p.iq.w = KD_FLAG_FDEP;
    p.fq.x = 0.05f * 200.0f;
    p.fq.y = 4.0f;
    auto err = [&](float depth) {
        return OneLeaf(p, {{0.2f, depth}, {0.8f, depth}, {0.5f, depth}}).log2Error();
    };
    const float inFocus = err(4.0f), nearFocus = err(4.4f), blurred = err(1.0f), farther = err(0.5f), miss = err(INFINITY);
    // CoC <= 1 px: no penalty, whatever the depth inside that range.
    EXPECT_EQ(inFocus, nearFocus);  // 10·|0.25 − 0.227| = 0.23 px
    // depth 1: CoC 7.5 px → log2 error lower by log2 7.5; depth 0.5: 17.5 px.
    EXPECT_NEAR(inFocus - blurred, std::log2(7.5f), 1e-4f);
    EXPECT_NEAR(inFocus - farther, std::log2(17.5f), 1e-4f);
    // A miss has 1/depth = 0: CoC 2.5 px; a CoC past 64 px is clamped.
    EXPECT_NEAR(inFocus - miss, std::log2(2.5f), 1e-4f);
    EXPECT_NEAR(inFocus - err(0.01f), 6.0f, 1e-4f);
}

TEST(KdMetric, ScalingRadianceAndLevelByPowersOfTwoLeavesTheErrorBitIdentical) {
    const std::vector<std::array<float, 2>> v = {{0.3f, 1.0f}, {0.7f, 1.0f}, {0.01f, 1.0f}, {2.5f, 1.0f}};
    const float ref = OneLeaf(params(3), v).log2Error();
    for (int k : {-100, -40, 7, 100}) {
        KdParams p = params(3);
        p.fp.w = std::ldexp(1.0f, -k);  // the level scale moves with the radiance
        std::vector<std::array<float, 2>> scaled = v;
        for (auto& s : scaled) s[0] = std::ldexp(s[0], k);
        EXPECT_EQ(OneLeaf(p, scaled).log2Error(), ref) << "k = " << k;
    }
}

TEST(KdMetric, ExactlyZeroLeafUnderALitParentHasTheFloorError) {
    // Deviation about the leaf's own mean: a leaf of zeros has D = 0, so only the
    // floor and the volume remain, whatever its ancestors saw (the paper's
    // |Y - f~| with f~ = 8 from the lit parent gave it the largest error).
    KdParams p = params(2);
    OneLeaf zeros(p, {{0.0f, 1.0f}, {0.0f, 1.0f}, {0.0f, 1.0f}}, KD_NONE, 8.0f);
    OneLeaf edge(p, {{0.0f, 1.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}}, KD_NONE, 0.5f);  // an edge, at its level
    const float floorError = zeros.w.nstat[1 * 4 + 2] + std::log2(KD_ERR_FLOOR);
    EXPECT_NEAR(zeros.log2Error(), floorError, 1e-5f);
    EXPECT_GT(edge.log2Error(), floorError + 1.0f);
}

TEST(KdMetric, ValuesOfTheCurrentGenerationAreInvisible) {
    // Generation bits: a sample of generation 2 does not steer generation 2.
    KdParams p = params(2);
    OneLeaf all(p, {{0.0f, 1.0f}, {1.0f, 1.0f}});
    Wave& w = all.w;
    w.sflag[1] |= 2u << KD_S_GEN_SHIFT;
    Kernels k = w.kernels();
    k.kdLeafError(0, 2u);  // generations 0, 1 visible: one value
    const float withoutIt = w.nstat[0];
    k.kdLeafError(0, 3u);  // generation 2 too: the edge shows
    EXPECT_LT(withoutIt, w.nstat[0]);
}

TEST(KdMetric, AnisotropyFollowsErrorDensityNotError) {
    // A flat leaf split in two: each child's error is half its parent's (half the
    // volume) but the densities are equal, so no anisotropy arises.
    KdParams p = params(2);
    p.iq.x = 8;  // Poisson tries: splits compute errors and anisotropy
    p.ir.w = 0;
    TreeSpec sp;
    sp.sampleCap = 16;
    sp.nodeCap = 64;
    for (int d = 0; d < 8; ++d) sp.rootHi[d] = sp.coreHi[d] = 1.0f;
    sp.pw = sp.ph = 16;
    Wave w;
    w.allocate(p, {sp});
    Kernels k = w.kernels();
    for (uint32_t i = 0; i < 12; ++i) {
        float pos[8] = {rngFloat(1u, 0u, i, 0u), rngFloat(1u, 0u, i, 1u)};
        uint32_t s = w.addSample(0, pos, KD_S_OWN | KD_S_EVAL);
        k.kdWriteValue(s, 0.5f, 0.5f, 0.5f, 1.0f, 0.0f, 0.0f);
    }
    k.kdBuild(0);
    ASSERT_GT(w.field(0, KT_NODE_COUNT), 1u);
    for (uint32_t n = 1; n < w.field(0, KT_NODE_COUNT); ++n)
        for (int d = 0; d < 2; ++d) EXPECT_EQ(w.naniso[n * KD_MAXD + d], 0.0f) << "node " << n;
}
