// kdtree_tree_test.cpp — kd-tree kernels on hand-made trees: deep D=7 trees with
// tiny volumes, and the validator catching corruption.
#include <gtest/gtest.h>

#include <cmath>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/error.h"
#include "sampler/validate_tree.h"

using namespace kdar::kd;

namespace {

KdParams params7() {
    KdParams p{};
    p.ip = uvec4(7u, 1u, 8u, 1u);
    p.iq = uvec4(8u, 8u, KD_NONE, 0u);
    p.ir = uvec4(16u, 16u, 0u, 0u);
    p.fp = vec4(0.6f, 3.0f, 4.0f, 1.0e-3f);
    p.fq = vec4(0.0f, 1.0f, 8.0f, 9.5367431640625e-07f);
    for (int d = 0; d < 8; ++d) p.scale[d] = 1.0f;
    return p;
}

// A wave with one D=7 tree whose samples cluster within 2^-30 of the origin.
Wave deepWave(uint32_t count) {
    Wave w;
    TreeSpec sp;
    sp.budget = 0;
    sp.sampleCap = count;
    sp.nodeCap = nodeCapacity(count, 8);
    for (int d = 0; d < 8; ++d) { sp.rootHi[d] = sp.coreHi[d] = 1.0f; }
    sp.pw = sp.ph = 1;
    w.allocate(params7(), {sp});
    Kernels k = w.kernels();
    for (uint32_t i = 0; i < count; ++i) {
        float p[7];
        for (int d = 0; d < 7; ++d)
            p[d] = (i < 16) ? rngFloat(3u, 0u, i, uint(d)) : rngFloat(3u, 1u, i, uint(d)) * 9.3132257e-10f;
        uint32_t s = w.addSample(0, p, KD_S_OWN | KD_S_EVAL);
        float v = float(i % 7);
        k.kdWriteValue(s, v, v, v, 1.0f, 0.0f, 0.0f);
    }
    buildAll(w);
    return w;
}

}  // namespace

TEST(KdTree, DeepD7TreeSplitsAndComparesTinyVolumes) {
    Wave w = deepWave(4000);
    const uint32_t nodes = w.field(0, KT_NODE_COUNT);
    float minVol = 0.0f;
    uint32_t leaves = 0;
    for (uint32_t n = 0; n < nodes; ++n) {
        if (n > 0) {  // a child is never larger than its parent, in log2 ...
            uint32_t par = w.nlink[n * 4 + 3];
            EXPECT_LE(w.nstat[n * 4 + 2], w.nstat[par * 4 + 2]) << n;
        }
        if (w.nlink[n * 4] != KD_NONE) {  // ... and one child of each split is strictly smaller
            uint32_t c0 = w.nlink[n * 4];
            EXPECT_LT(std::min(w.nstat[c0 * 4 + 2], w.nstat[(c0 + 1) * 4 + 2]), w.nstat[n * 4 + 2]) << n;
        }
        if (w.nlink[n * 4] != KD_NONE) continue;
        leaves++;
        EXPECT_LE(w.nlink[n * 4 + 2], 8u);
        EXPECT_TRUE(std::isfinite(w.nstat[n * 4]));
        minVol = std::min(minVol, w.nstat[n * 4 + 2]);
    }
    EXPECT_LT(minVol, -200.0f);  // linear volume would be far below FLT_MIN
    EXPECT_GT(leaves, 4000u / 8u);
    EXPECT_NO_THROW(kdar::sampler::validateWave(w, "test", true));
    // The heap pops leaves in non-increasing error order (ties: lower node index).
    Kernels k = w.kernels();
    float last = 3.0e38f;
    uint32_t lastNode = 0;
    for (uint32_t i = 0; i < leaves; ++i) {
        uint32_t n = k.kdHeapPop(0);
        ASSERT_NE(n, KD_NONE);
        float e = w.nstat[n * 4];
        EXPECT_TRUE(e < last || (e == last && n > lastNode));
        last = e;
        lastNode = n;
    }
    EXPECT_EQ(k.kdHeapPop(0), KD_NONE);
}

TEST(KdTree, TinyLeafStillAcceptsDarts) {
    // The radius of a 2^-200 leaf is finite and positive; a dart lands inside the leaf.
    Wave w = deepWave(2000);
    Kernels k = w.kernels();
    uint32_t n = k.kdHeapPop(0);
    uint32_t tiny = n;
    for (uint32_t i = 0; i < w.field(0, KT_NODE_COUNT); ++i)
        if (w.nlink[i * 4] == KD_NONE && w.nstat[i * 4 + 2] < w.nstat[tiny * 4 + 2]) tiny = i;
    float l2r = kdLog2Radius(w.nstat[tiny * 4 + 2], 8.0f, 7u, 0.6f);
    EXPECT_TRUE(std::isfinite(l2r));
    EXPECT_LT(l2r, -25.0f);
    w.ddat[0] = tiny;
    w.ddat[1] = KD_D_VALID;
    k.kdThrowDart(0);
    for (int d = 0; d < 7; ++d) {
        EXPECT_GE(w.dpos[d], w.nlo[size_t(tiny) * KD_MAXD + d]);
        EXPECT_LT(w.dpos[d], w.nhi[size_t(tiny) * KD_MAXD + d]);
    }
}

TEST(KdTree, ValidatorCatchesCorruption) {
    {
        Wave w = deepWave(300);
        // Move a sample of some leaf outside that leaf's box.
        uint32_t leaf = 0;
        while (w.nlink[leaf * 4] != KD_NONE || w.nlink[leaf * 4 + 1] == KD_NONE) leaf++;
        uint32_t s = w.nlink[leaf * 4 + 1];
        w.spos[size_t(s) * KD_MAXD] = w.nhi[size_t(leaf) * KD_MAXD] + 0.01f;
        EXPECT_THROW(kdar::sampler::validateWave(w, "test", true), kdar::Error);
    }
    {
        Wave w = deepWave(300);
        w.nlink[0 * 4 + 2] += 1;  // root count inconsistent
        EXPECT_THROW(kdar::sampler::validateWave(w, "test", true), kdar::Error);
    }
    {
        Wave w = deepWave(300);
        uint32_t c0 = w.nlink[0];
        w.nhi[size_t(c0) * KD_MAXD + 6] = 0.5f;  // children no longer tile the root
        EXPECT_THROW(kdar::sampler::validateWave(w, "test", true), kdar::Error);
    }
    {
        Wave w = deepWave(300);
        uint32_t leaf = 0;
        while (w.nlink[leaf * 4] != KD_NONE || w.nlink[leaf * 4 + 1] == KD_NONE) leaf++;
        uint32_t s = w.nlink[leaf * 4 + 1];
        w.snext[s] = s;  // cycle: a sample listed twice
        EXPECT_THROW(kdar::sampler::validateWave(w, "test", true), kdar::Error);
    }
}
