// random_sampler_test.cpp — the baseline sampler: exactness on constants,
// convergence to closed-form pixel integrals, independence from thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "analytic_integrands.h"
#include "kdar/error.h"
#include "kdar/sampler.h"

using namespace kdar;
using namespace kdar::test;

namespace {

SamplerSettings settings(int w, int h, int spp, int threads = 0) {
    SamplerSettings s;
    s.width = w;
    s.height = h;
    s.spp = spp;
    s.seed = 11;
    s.threads = threads;
    return s;
}

}  // namespace

TEST(RandomSampler, ConstantIntegrandGivesExactlyConstantImage) {
    // 0.25 is a power of two: sums of 16 of them and the division are exact.
    ConstantIntegrand f(makeRenderSpace(true, true, true), 0.25f);
    RenderResult r = renderRandom(f, settings(17, 9, 16));
    for (float v : r.image.rgb) ASSERT_EQ(v, 0.25f);
    for (float v : r.image.aovs.at("spp")) ASSERT_EQ(v, 16.0f);
    for (float v : r.image.aovs.at("weight")) ASSERT_EQ(v, 1.0f);
    EXPECT_EQ(r.stats.get("NT"), 17.0 * 9.0 * 16.0);
}

TEST(RandomSampler, ConvergesToPixelIntegralsAtMonteCarloRate) {
    LinearIntegrand f(makeRenderSpace(true, false, true));
    const int W = 8, H = 8;
    double rmse[2];
    int spps[2] = {16, 1024};
    for (int k = 0; k < 2; ++k) {
        RenderResult r = renderRandom(f, settings(W, H, spps[k]));
        double se = 0.0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double e = r.image.rgb[(y * W + x) * 3] - f.pixelIntegral(x, y, W, H);
                se += e * e;
                EXPECT_EQ(r.image.rgb[(y * W + x) * 3 + 1], 0.5f);
            }
        rmse[k] = std::sqrt(se / (W * H));
    }
    // Error ∝ 1/sqrt(spp): 64× the samples → ~8× smaller (allow 4×..16×).
    EXPECT_GT(rmse[0] / rmse[1], 4.0);
    EXPECT_LT(rmse[0] / rmse[1], 16.0);
    EXPECT_LT(rmse[1], 0.02);
}

TEST(RandomSampler, BitwiseIdenticalForAnyThreadCount) {
    LinearIntegrand f(makeRenderSpace(true, true, true));
    RenderResult one = renderRandom(f, settings(23, 19, 8, 1));
    for (int threads : {2, 8}) {
        RenderResult many = renderRandom(f, settings(23, 19, 8, threads));
        ASSERT_EQ(one.image.rgb.size(), many.image.rgb.size());
        EXPECT_EQ(0, std::memcmp(one.image.rgb.data(), many.image.rgb.data(),
                                 one.image.rgb.size() * sizeof(float)))
            << threads << " threads";
    }
    // A different seed must change the image.
    SamplerSettings other = settings(23, 19, 8, 1);
    other.seed = 12;
    RenderResult diff = renderRandom(f, other);
    EXPECT_NE(0, std::memcmp(one.image.rgb.data(), diff.image.rgb.data(), one.image.rgb.size() * sizeof(float)));
}

// Column 0 is NaN everywhere: its 4 rows × 2 samples are removed and counted,
// the first at pixel (0, 0); the pixel holds no sample (0, spp AOV 0), the
// others are exactly 1, and no NaN reaches the image.
TEST(RandomSampler, NonFiniteRadianceIsRemovedCountedAndLocated) {
    NanColumnIntegrand f(makeRenderSpace(false, false, false), 6);
    const RenderResult r = renderRandom(f, settings(6, 4, 2));
    EXPECT_EQ(r.stats.get("nonfinite"), 8.0);
    EXPECT_EQ(r.stats.get("nonfinite_first_x"), 0.0);
    EXPECT_EQ(r.stats.get("nonfinite_first_y"), 0.0);
    const std::vector<float>& spp = r.image.aovs.at("spp");
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) {
            const size_t p = size_t(y) * 6 + x;
            EXPECT_EQ(r.image.rgb[p * 3], x == 0 ? 0.0f : 1.0f) << x << "," << y;
            EXPECT_EQ(spp[p], x == 0 ? 0.0f : 2.0f) << x << "," << y;
        }
}

// 2^24 + 4096 samples of 1 in one pixel: the mean is exactly 1 (a float sum
// stalls at 2^24 and gives 0.99976), and the evaluation runs in bounded batches
// (one batch of all samples would hold 1 GB).
TEST(RandomSampler, HugeSampleCountsKeepTheMeanAndBoundedMemory) {
    ConstantIntegrand f(makeRenderSpace(false, false, false), 1.0f);
    const RenderResult r = renderRandom(f, settings(1, 1, (1 << 24) + 4096));
    EXPECT_EQ(r.image.rgb[0], 1.0f);
    EXPECT_EQ(r.stats.get("nonfinite"), 0.0);
    EXPECT_LT(r.stats.peakBytes, size_t(64) << 20);
}

TEST(RandomSampler, RejectsImpossibleSettings) {
    ConstantIntegrand f(makeRenderSpace(false, false, false), 1.0f);
    EXPECT_THROW(renderRandom(f, settings(0, 4, 1)), Error);
    EXPECT_THROW(renderRandom(f, settings(4, -1, 1)), Error);
    EXPECT_THROW(renderRandom(f, settings(4, 4, 0)), Error);
}
