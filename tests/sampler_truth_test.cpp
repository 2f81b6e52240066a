// sampler_truth_test.cpp — every sampler against the exact pixel means of the
// analytic cases (kdar/analytic.h), over fixed seeds, like Mitsuba's z-tests:
// the image mean and the edge-band mean within a few standard errors of the
// truth, no leak into exactly-zero footprints, no value lost where a sample
// landed, HDR stripes that keep their values, the same bits at any radiance
// scale 2^k. The measurement behind them is kdar/convergence.h (bench/ prints it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "kdar/analytic.h"
#include "kdar/convergence.h"
#include "kdar/sampler.h"

using namespace kdar;
using namespace kdar::analytic;

namespace {

constexpr int kW = 32, kH = 32, kSeeds = 6, kPixelSamplerSeeds = 16, kSpp = 64;
constexpr double kZ = 5.0;  // "a few standard errors": Student's t with 5 dof exceeds 5 with p = 0.4 %

// Settings for one kW × kH render at spp samples per pixel.
SamplerSettings settingsAt(int spp) {
    SamplerSettings s;
    s.width = kW;
    s.height = kH;
    s.spp = spp;
    return s;
}

class Truth : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(Truth, EveryUnbiasedSamplerIsAndNoSamplerLeaksOrLoses) {
    const AnalyticIntegrand c = makeCase(GetParam(), kW, kH);
    for (const std::string& name : samplerNames()) {
        // The pixel samplers and the kd-tree at 32 × 32 cost little: more seeds make their t-test sharper
        // (with 5 degrees of freedom |t| > 5 still happens once in 250 cases).
        // The kd-tree's steered stage 2 cuts the small light's error 1000-fold, so
        // that 6 seeds estimate its bias² to about ±40 % of it: 16 (0.01 s each).
        const int seeds = name == "mdas" ? kSeeds : kPixelSamplerSeeds;
        const Convergence r = measure(c, name, SamplerFn(samplerByName(name)), SamplerSettings{}, kSpp, seeds);
        SCOPED_TRACE(formatRow(nullptr) + "\n" + formatRow(&r));
        EXPECT_EQ(r.lostPositives, 0) << "pixels left 0 where a sample of positive value landed";
        // mdas reconstructs each leaf's mean over its whole box, into pixels whose
        // footprint is zero, and from the values that steered it: biased and
        // leaking by definition (docs/baselines.md gives the measured size).
        if (name == "mdas") continue;
        EXPECT_EQ(r.zeroLeaks, 0) << "pixels whose truth is exactly 0 are not";
        // mitchell steers by the samples it then averages and is biased by design
        // where its base rate misses a feature (BaselineSamplers.MitchellIsBiased...).
        if (name == "mitchell") continue;
        EXPECT_LT(std::abs(r.meanZ()), kZ) << "image mean off the truth";
        EXPECT_LT(std::abs(r.bandZ()), kZ) << "edge-band mean off the truth";
        // The target is bias² <= 10 % of the MSE at 64 spp; estimated from 6
        // seeds the bias² carries about ±10 % of the MSE itself, so the test allows 25 %.
        EXPECT_LT(r.bias2, 0.25 * r.relMSE) << "bias² is too large a part of the error";
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, Truth, ::testing::ValuesIn(caseNames()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                             std::string n = i.param;
                             for (char& ch : n) if (ch == '-') ch = '_';
                             return n;
                         });

// 1e30 and 1e-30 stripes side by side, and a ramp over 60 decades: every pixel
// keeps its value (one exponent per pixel accumulator, accum.h). A pixel wholly
// inside a stripe is exact to float rounding; no pixel is 0.
TEST(TruthHdr, StripesKeepTheirValuesAndNoPixelIsZero) {
    const AnalyticIntegrand c = makeCase("hdr-ramp", kW, kH);
    const std::vector<double> truth = c.exactImage();
    const SamplerSettings s = settingsAt(16);
    for (int k = 0; k < 2; ++k) {
        const RenderResult r = k == 0 ? renderKdTree(c, s) : renderRandom(c, s);
        int flat = 0;
        for (int y = kH / 2 + 1; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const size_t p = size_t(y) * kW + x;
                const double t = truth[p * 3];
                // Wholly inside a stripe: 1e30 or 1e-30 exactly (the stripes are 3.5 px wide).
                if (t != 1.0e30 && t != 1.0e-30) continue;
                flat++;
                EXPECT_NEAR(r.image.rgb[p * 3] / t, 1.0, 1e-5) << (k == 0 ? "kdtree" : "random") << " at " << x << "," << y;
            }
        EXPECT_GT(flat, kW * 4);
        for (size_t p = 0; p < size_t(kW) * kH; ++p)
            ASSERT_GT(r.image.rgb[p * 3], 0.0f) << (k == 0 ? "kdtree" : "random") << " pixel " << p;
    }
}

namespace {
// The analytic case with every value multiplied by 2^k (exact in float).
class Scaled final : public Integrand {
public:
    Scaled(const Integrand& f, int k) : f_(f), k_(k) {}
    const RenderSpace& space() const override { return f_.space(); }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        f_.evaluate(p, n, out);
        for (std::size_t i = 0; i < n; ++i)
            for (float& c : out[i].rgb) c = std::ldexp(c, k_);
    }

private:
    const Integrand& f_;
    int k_;
};
}  // namespace

// The error metric is relative to the image's level, a power of two from the
// stage-1 seeds: radiance × 2^k gives bit-identical sample positions and the
// image × 2^k bit for bit, for |k| <= 100.
TEST(TruthScale, RadianceTimesPowerOfTwoGivesTheSameSamplesAndAScaledImage) {
    const AnalyticIntegrand c = makeCase("defocus-rects", kW, kH);
    const SamplerSettings s = settingsAt(8);
    const RenderResult ref = renderKdTree(c, s);
    for (int k : {-100, -37, 1, 64, 100}) {
        const Scaled f(c, k);
        const RenderResult r = renderKdTree(f, s);
        EXPECT_EQ(r.stats.get("position_hash"), ref.stats.get("position_hash")) << "k = " << k;
        for (size_t i = 0; i < ref.image.rgb.size(); ++i)
            ASSERT_EQ(r.image.rgb[i], std::ldexp(ref.image.rgb[i], k)) << "k = " << k << " value " << i;
    }
}

// An exactly-zero flat region gets no more samples than its share: the pixels
// far from the lit block of zero-beside-lit get at most spp on average. At
// 64 × 64 (at 32 × 32 and 16 spp stage 1's 160–820 samples cannot tell the
// regions apart, so every region gets its share to ±0.5 %).
TEST(TruthShare, ZeroRegionsGetNoMoreThanTheirShare) {
    const int W = 64, H = 64;
    const AnalyticIntegrand c = makeCase("zero-beside-lit", W, H);
    const std::vector<double> truth = c.exactImage();
    SamplerSettings s = settingsAt(16);
    s.width = W;
    s.height = H;
    const RenderResult r = renderKdTree(c, s);
    double spp = 0;
    int n = 0;
    for (int y = 2; y < H - 2; ++y)
        for (int x = 2; x < W - 2; ++x) {
            bool zero = true;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) zero = zero && truth[(size_t(y + dy) * W + x + dx) * 3] == 0.0;
            if (!zero) continue;
            spp += r.image.aovs.at("spp")[size_t(y) * W + x];
            n++;
        }
    ASSERT_GT(n, 50);
    EXPECT_LE(spp / n, 16.0) << "zero pixels get " << spp / n << " samples each";
    EXPECT_GE(spp / n, 2.0) << "every generation still covers them";
}
