// extremes_test.cpp — both samplers at the edges of the documented ranges
// (docs/limits.md; ctest label "extremes"): radiance from 0 and FLT_MIN to
// 3e38, every sampler parameter at both ends of its range, one-pixel-wide and
// one-pixel-high images, D = 2 and D = 7. The expectations are closed forms
// (a constant image is that constant; a linear integrand's image mean is
// known), the tree validator runs between stages, and no pixel may be
// non-finite or denormal.
#include <gtest/gtest.h>

#include <cfloat>
#include <cstdio>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "analytic_integrands.h"
#include "kd_parameter_extremes.h"
#include "kdar/error.h"
#include "kdar/sampler.h"

using namespace kdar;
using kdar::test::ConstantIntegrand;
using kdar::test::LinearIntegrand;
using kdar::test::KdParameterExtreme;
using kdar::test::kdParameterExtremes;

namespace {

RenderSpace spaceD(int D) { return D == 2 ? makeRenderSpace(false, false, false) : makeRenderSpace(true, true, true); }

SamplerSettings settings(int W, int H, int spp) {
    SamplerSettings s;
    s.width = W;
    s.height = H;
    s.spp = spp;
    s.seed = 5;
    s.validate = true;
    return s;
}

RenderResult render(bool kd, const Integrand& f, const SamplerSettings& s) {
    return kd ? renderKdTree(f, s) : renderRandom(f, s);
}

// Every channel value finite and not denormal.
void expectNormalNumbers(const Image& img, const std::string& what) {
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        ASSERT_TRUE(std::isfinite(img.rgb[i])) << what << " value " << i;
        ASSERT_NE(std::fpclassify(img.rgb[i]), FP_SUBNORMAL) << what << " value " << i;
    }
}

}  // namespace

// A constant c is the image, for c at both ends of the accumulators' range
// (shaders/kdtree/accum.h) and 3e38 near FLT_MAX, at D = 2 and D = 7.
TEST(Extremes, ConstantRadianceAcrossTheFloatRangeIsTheImage) {
    for (float c : {0.0f, FLT_MIN, 1e-30f, 1.0f, 1e30f, 3e38f})
        for (int D : {2, 7})
            for (bool kd : {true, false}) {
                char cText[32];
                std::snprintf(cText, sizeof cText, "%g", double(c));
                const std::string what =
                    std::string(kd ? "kdtree" : "random") + " D " + std::to_string(D) + " c " + cText;
                const ConstantIntegrand f(spaceD(D), c);
                const RenderResult r = render(kd, f, settings(12, 8, 8));
                expectNormalNumbers(r.image, what);
                for (size_t i = 0; i < r.image.rgb.size(); ++i) {
                    if (c == 0.0f) ASSERT_EQ(r.image.rgb[i], 0.0f) << what;
                    else ASSERT_NEAR(r.image.rgb[i] / c, 1.0f, 1e-5f) << what << " value " << i;
                }
            }
}

// Radiance below FLT_MIN (denormal, 1e-40; and 2^-149, the smallest) is
// flushed to 0 by every sampler (DESIGN.md §5: no denormals, a GPU may flush
// them where the CPU keeps them): the image is exactly 0, and with the
// validator on no float array of any kd-tree wave holds a denormal.
TEST(Extremes, DenormalRadianceIsFlushedToZeroEverywhere) {
    for (float c : {1e-40f, std::nextafter(0.0f, 1.0f)})
        for (int D : {2, 7})
            for (bool kd : {true, false}) {
                const std::string what = std::string(kd ? "kdtree" : "random") + " D " + std::to_string(D);
                const ConstantIntegrand f(spaceD(D), c);
                const RenderResult r = render(kd, f, settings(12, 8, 8));
                for (float v : r.image.rgb) ASSERT_EQ(v, 0.0f) << what << " c " << c;
            }
}

// Images one pixel wide or high, and one pixel: a constant is still the image.
TEST(Extremes, OnePixelWideHighAndSingleImages) {
    const ConstantIntegrand f(spaceD(7), 0.5f);
    for (auto [W, H] : {std::pair{1, 1}, std::pair{1, 4096}, std::pair{4096, 1}})
        for (bool kd : {true, false}) {
            const RenderResult r = render(kd, f, settings(W, H, 4));
            ASSERT_EQ(r.image.rgb.size(), size_t(W) * H * 3);
            for (float v : r.image.rgb) ASSERT_NEAR(v, 0.5f, 1e-6f) << W << "x" << H << (kd ? " kdtree" : " random");
        }
}

// Each kd-tree parameter at both ends of its CLI range, with the validator on:
// the render completes, every value is a normal number, and the image mean of
// the linear integrand is its closed form within the noise of 16 spp.
TEST(Extremes, EveryKdTreeParameterAtBothEndsOfItsRange) {
    const std::vector<KdParameterExtreme> cases = kdParameterExtremes();
    for (int D : {2, 7}) {
        const LinearIntegrand f(spaceD(D));
        const int W = 16, H = 12;
        double truth = 0.0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) truth += f.pixelIntegral(x, y, W, H);
        truth /= W * H;
        for (const KdParameterExtreme& c : cases) {
            const std::string what = std::string(c.name) + " D " + std::to_string(D);
            SamplerSettings s = settings(W, H, 16);
            s.u0 = 16;  // several subspaces, so that waves and borders are exercised
            c.set(s);
            RenderResult r;
            try {
                r = renderKdTree(f, s);
            } catch (const Error& e) {
                ADD_FAILURE() << what << ": " << e.what();
                continue;
            }
            expectNormalNumbers(r.image, what);
            double mean = 0.0;
            for (size_t p = 0; p < size_t(W) * H; ++p) mean += r.image.rgb[p * 3];
            mean /= W * H;
            EXPECT_NEAR(mean / truth, 1.0, 0.01) << what;
            EXPECT_EQ(r.stats.get("samples"), double(W) * H * 16) << what << ": every sample of the budget is taken";
            // The cases that bound the waves must have made several.
            if (c.name == std::string("mem 128 KiB") || c.name == std::string("waves of 1")) {
                EXPECT_GT(r.stats.get("waves"), 1.0) << what;
            }
            EXPECT_LE(r.stats.peakBytes, s.memBytes) << what << ": the sampler keeps to --mem";
        }
    }
}

// ρ beyond 1 is refused by the library (and beyond 0.75 by the CLI).
TEST(Extremes, PoissonRadiusFactorAboveOneIsRefused) {
    const LinearIntegrand f(spaceD(2));
    SamplerSettings s = settings(8, 8, 4);
    s.rho = 1.5f;
    s.dartTries = 8;
    EXPECT_THROW(renderKdTree(f, s), Error);
}

// The two ends of the subspace count: one subspace for the whole space (u0
// above NI) and over 100 000 (u0 = 2, ω = 1 puts NI at 5 % of NT = 157 286
// stage-1 samples, leaves of at most 2): the validator passes every wave, no
// sample of the budget is lost, and the image mean of the linear integrand is
// its closed form.
TEST(Extremes, OneSubspaceAndMoreThanAHundredThousand) {
    struct Case {
        int W, H, spp, u0;
        double omega;
        bool many;
    };
    for (const Case c : {Case{16, 12, 16, 1 << 20, 0.5, false}, Case{256, 256, 48, 2, 1.0, true}}) {
        const LinearIntegrand f(spaceD(2));
        double truth = 0.0;
        for (int y = 0; y < c.H; ++y)
            for (int x = 0; x < c.W; ++x) truth += f.pixelIntegral(x, y, c.W, c.H);
        truth /= double(c.W) * c.H;
        SamplerSettings s = settings(c.W, c.H, c.spp);
        s.u0 = c.u0;
        s.omega = c.omega;
        const RenderResult r = renderKdTree(f, s);
        const double subspaces = r.stats.get("NDelta");
        if (c.many) {
            EXPECT_GE(subspaces, 100000.0);
            EXPECT_GT(r.stats.get("waves"), 1.0);
        } else {
            EXPECT_EQ(subspaces, 1.0);
        }
        expectNormalNumbers(r.image, "subspaces " + std::to_string(subspaces));
        EXPECT_EQ(r.stats.get("samples"), double(c.W) * c.H * c.spp);
        double mean = 0.0;
        for (size_t p = 0; p < size_t(c.W) * c.H; ++p) mean += r.image.rgb[p * 3];
        mean /= double(c.W) * c.H;
        EXPECT_NEAR(mean / truth, 1.0, 0.01) << subspaces << " subspaces";
    }
}

// A --mem below what one wave of one subspace needs is refused, naming a
// budget that is enough, rather than exceeded silently; that budget renders.
TEST(Extremes, MemoryBudgetBelowOneSubspaceIsRefusedNamingABudgetThatIsEnough) {
    const LinearIntegrand f(spaceD(7));
    SamplerSettings s = settings(16, 12, 16);
    s.u0 = 16;
    s.generations = 2;  // stored darts: a subspace holds its samples (direct ones fit in 64 KiB here)
    s.memBytes = 1 << 16;
    try {
        renderKdTree(f, s);
        ADD_FAILURE() << "64 KiB accepted";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("--mem 64.0 KiB is too small"), std::string::npos) << msg;
        EXPECT_NE(msg.find("the plan needs"), std::string::npos) << msg;
        EXPECT_LT(msg.size(), 400u) << "the terminal cuts longer messages: " << msg;
        EXPECT_NE(msg.find("a smaller --u0"), std::string::npos) << "the remedy when the largest subspace is the problem: " << msg;
        // "--mem N (… MiB) is enough": N renders within itself.
        const std::size_t at = msg.find("; --mem ");
        ASSERT_NE(at, std::string::npos) << "no budget named as enough: " << msg;
        ASSERT_NE(msg.find(") is enough", at), std::string::npos) << msg;
        const std::size_t enough = std::stoull(msg.substr(at + 8));
        EXPECT_GT(enough, s.memBytes) << msg;
        s.memBytes = enough;
        const RenderResult r = renderKdTree(f, s);
        EXPECT_LE(r.stats.peakBytes, enough) << msg;
    }
}

// The plan at the bytes a small budget's plan lacks can need more still (more
// stage-1 samples at a larger budget, hence other subspaces): the named budget
// is the first one, going up from there, that was planned and fits.
TEST(Extremes, TheBudgetNamedAsEnoughIsPlannedAtEveryTooSmallBudget) {
    const LinearIntegrand f(spaceD(7));
    int refused = 0;
    for (std::size_t mem : {std::size_t(1) << 16, std::size_t(96) << 10, std::size_t(160) << 10}) {
        SamplerSettings s = settings(24, 16, 16);
        s.u0 = 16;
        s.generations = 2;
        s.memBytes = mem;
        try {
            renderKdTree(f, s);
            continue;  // this budget fits
        } catch (const MemoryBudgetError& e) {
            const std::string msg = e.what();
            const std::size_t at = msg.find("; --mem ");
            ASSERT_NE(at, std::string::npos) << msg;
            s.memBytes = std::stoull(msg.substr(at + 8));
            EXPECT_NO_THROW(renderKdTree(f, s)) << "--mem " << mem << ": " << msg;
            ++refused;
        }
    }
    EXPECT_GE(refused, 1) << "no budget here was too small: the test checks nothing";
}

// spp 1 and 4096 (a small image), both samplers, and a linear integrand whose
// pixels are known: spp 1 is finite and near, spp 4096 close.
TEST(Extremes, SamplesPerPixelAtBothEnds) {
    const LinearIntegrand f(spaceD(7));
    for (int spp : {1, 4096})
        for (bool kd : {true, false}) {
            const int W = spp == 1 ? 32 : 4, H = spp == 1 ? 24 : 3;
            const RenderResult r = render(kd, f, settings(W, H, spp));
            expectNormalNumbers(r.image, "spp " + std::to_string(spp));
            double worst = 0.0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x)
                    worst = std::max(worst, std::abs(r.image.rgb[(size_t(y) * W + x) * 3] -
                                                     f.pixelIntegral(x, y, W, H)));
            EXPECT_LT(worst, spp == 1 ? 1.0 : 0.02) << (kd ? "kdtree" : "random") << " spp " << spp;
        }
}

// --image-scale beyond 2^±10 is refused by the sampler (and by the CLI):
// 1e30 made every dart accepted, 1e-19 made denormal distances.
TEST(Extremes, ImageScaleBeyondItsRangeIsRefused) {
    const LinearIntegrand f(spaceD(3));
    for (float bad : {1e-19f, 1.0f / 2048.0f, 2048.0f, 1e30f, -1.0f}) {
        SamplerSettings s = settings(8, 8, 4);
        s.imageScale = bad;
        EXPECT_THROW(renderKdTree(f, s), Error) << bad;
    }
}
