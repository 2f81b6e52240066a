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

TEST(RandomSampler, NonFiniteRadianceIsAnErrorNamingThePixel) {
    NanColumnIntegrand f(makeRenderSpace(false, false, false), 6);
    try {
        renderRandom(f, settings(6, 4, 2));
        FAIL() << "expected kdar::Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("pixel (0,"), std::string::npos) << e.what();
    }
}

TEST(RandomSampler, RejectsImpossibleSettings) {
    ConstantIntegrand f(makeRenderSpace(false, false, false), 1.0f);
    EXPECT_THROW(renderRandom(f, settings(0, 4, 1)), Error);
    EXPECT_THROW(renderRandom(f, settings(4, -1, 1)), Error);
    EXPECT_THROW(renderRandom(f, settings(4, 4, 0)), Error);
}
