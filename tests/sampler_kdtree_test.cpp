// sampler_kdtree_test.cpp — renderKdTree end to end on analytic integrands
// (DESIGN.md §3–§5): exact sample totals, weights, constant images, convergence,
// adaptivity, NaN and noise removal, generations, determinism. The statistical
// tests against exact truth are in sampler_truth_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>

#include "cpu_reference/parallel.h"
#include "kdar/sampler.h"

using namespace kdar;

namespace {

class FnIntegrand : public Integrand {
public:
    FnIntegrand(RenderSpace s, std::function<float(const float*)> f) : space_(std::move(s)), f_(std::move(f)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        const int D = space_.D();
        for (std::size_t i = 0; i < n; ++i) {
            float v = f_(p + i * D);
            out[i].rgb[0] = out[i].rgb[1] = out[i].rgb[2] = v;
            out[i].depth = 1.0f;
        }
    }
private:
    RenderSpace space_;
    std::function<float(const float*)> f_;
};

RenderSpace spaceD(int D) {
    if (D == 2) return makeRenderSpace(false, false, false);
    if (D == 3) return makeRenderSpace(true, false, false);
    if (D == 4) return makeRenderSpace(false, true, false);
    if (D == 5) return makeRenderSpace(true, true, false);
    return makeRenderSpace(true, true, true);  // 7
}

SamplerSettings small(int W, int H, int spp) {
    SamplerSettings s;
    s.width = W;
    s.height = H;
    s.spp = spp;
    s.seed = 11;
    s.u0 = 16;
    return s;
}

double sum(const std::vector<float>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// 0.5 + 0.25 sin(2πx) cos(2πy) + 0.2 Σ_{d>=2} (p_d − 1/2): pixel integral in closed form.
float smooth(const float* p, int D) {
    const float tau = 6.2831853f;
    float v = 0.5f + 0.25f * std::sin(tau * p[0]) * std::cos(tau * p[1]);
    for (int d = 2; d < D; ++d) v += 0.2f * (p[d] - 0.5f);
    return v;
}
double smoothPixel(int x, int y, int W, int H) {
    const double tau = 6.283185307179586;
    double x0 = double(x) / W, x1 = double(x + 1) / W, y0 = double(y) / H, y1 = double(y + 1) / H;
    double ix = (std::cos(tau * x0) - std::cos(tau * x1)) / tau, iy = (std::sin(tau * y1) - std::sin(tau * y0)) / tau;
    return 0.5 + 0.25 * ix * iy / ((x1 - x0) * (y1 - y0));
}
double relMSE(const Image& img) {
    double e = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            double r = smoothPixel(x, y, img.width, img.height), v = img.rgb[(size_t(y) * img.width + x) * 3];
            e += (v - r) * (v - r) / (r * r + 0.01);
        }
    return e / double(img.pixelCount());
}

}  // namespace

TEST(KdSampler, ExactSampleTotalWeightsAndConstantImage) {
    for (int D : {2, 3, 7}) {
        FnIntegrand f(spaceD(D), [](const float*) { return 0.375f; });
        SamplerSettings s = small(24, 20, 6);
        s.validate = true;
        RenderResult r = renderKdTree(f, s);
        const double NT = 24.0 * 20 * 6;
        EXPECT_EQ(r.stats.get("samples"), NT) << "D=" << D;
        EXPECT_EQ(sum(r.image.aovs.at("spp")), NT) << "D=" << D;
        EXPECT_EQ(r.stats.get("outliers"), 0.0);
        for (float w : r.image.aovs.at("weight")) EXPECT_NEAR(w, 1.0f, 1e-5f) << "D=" << D;
        // Σ v·w / Σ w with every product rounded once (accum.h): constant to 2^-20.
        for (float v : r.image.rgb) ASSERT_NEAR(v, 0.375f, 0.375f * 1e-6f) << "D=" << D;
        EXPECT_GE(r.stats.get("NDelta"), 2.0);
    }
}

TEST(KdSampler, ErrorFallsWithBudgetAndBeatsRandomOnASmoothIntegrand) {
    // The closed-form pixel means of smooth(); the random sampler at the same spp
    // is the baseline (its relMSE is σ²/spp): the per-pixel strata of the
    // generations must do clearly better (docs/sampler.md, "Generations").
    for (int D : {2, 3}) {
        FnIntegrand f(spaceD(D), [D](const float* p) { return smooth(p, D); });
        double prev = 1e9;
        for (int spp : {1, 4, 16}) {
            SamplerSettings s = small(32, 32, spp);
            double e = relMSE(renderKdTree(f, s).image);
            EXPECT_LT(e, prev) << "D=" << D << " spp=" << spp;
            prev = e;
        }
        SamplerSettings s = small(32, 32, 16);
        const double random = relMSE(renderRandom(f, s).image);
        EXPECT_LT(prev, 0.5 * random) << "D=" << D << ": kd-tree " << prev << ", random " << random;
    }
}

TEST(KdSampler, MoreSamplesAtMovingEdgeThanInFlatRegion) {
    // D=3 (x, y, t): an edge moving from x=0.4 to 0.6 over the shutter.
    FnIntegrand f(spaceD(3), [](const float* p) { return p[0] < 0.4f + 0.2f * p[2] ? 1.0f : 0.0f; });
    // The adaptive plan needs stage-1 samples to see the edge: ω = 1 gives a 32 × 32
    // image 5 % of its samples there (the default ω = 0, 1 %, is 82 samples).
    SamplerSettings s = small(32, 32, 8);
    s.omega = 1.0;
    RenderResult r = renderKdTree(f, s);
    const auto& spp = r.image.aovs.at("spp");
    double edge = 0, flat = 0;
    int ne = 0, nf = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            double c = (x + 0.5) / 32;
            if (c > 0.4 && c < 0.6) { edge += spp[y * 32 + x]; ne++; }
            if (c < 0.2 || c > 0.8) { flat += spp[y * 32 + x]; nf++; }
        }
    EXPECT_GT(edge / ne, 1.5 * flat / nf) << "edge " << edge / ne << " flat " << flat / nf;
}

TEST(KdSampler, NaNsAreAlwaysRemovedAndCounted) {
    // A whole pixel column of NaN: samples land there for sure. They are removed
    // with or without noise removal, counted, and the column takes the leaf means
    // of its neighbours (the fallback), never NaN.
    FnIntegrand f(spaceD(2), [](const float* p) { return p[0] * 32.0f >= 20.0f && p[0] * 32.0f < 21.0f ? std::nanf("") : 0.5f; });
    for (int knn : {0, 8}) {
        SamplerSettings s = small(32, 32, 8);
        s.knn = knn;
        RenderResult r = renderKdTree(f, s);
        EXPECT_GE(r.stats.get("nonfinite"), 32.0 * 8 * 0.5) << "knn " << knn;
        for (float v : r.image.rgb) ASSERT_NEAR(v, 0.5f, 1e-6f) << "knn " << knn;
    }
}

TEST(KdSampler, OutlierRemovalRemovesAHotSampleEverywhereItLands) {
    // 1 sample in 10000 is hot (a hash of its x coordinate's bits): all of them
    // must go. Rare enough that two hot samples share a kNN group (where they
    // hide each other: not what this tests) in about 1 % of renders; 13 expected.
    FnIntegrand f(spaceD(3), [](const float* p) {
        uint32_t h;
        std::memcpy(&h, &p[0], 4);
        h = h * 2654435761u;
        return (h >> 8) % 10000 == 0 ? 50.0f : 0.25f + 0.1f * p[1];
    });
    SamplerSettings s = small(128, 128, 8);
    s.knn = 8;  // noise removal is off by default (docs/sampler.md)
    RenderResult r = renderKdTree(f, s);
    EXPECT_GT(r.stats.get("outliers"), 5.0);
    for (float v : r.image.rgb) ASSERT_LT(v, 0.5f);
    s.knn = 0;  // switched off: the hot samples stay in the image
    RenderResult off = renderKdTree(f, s);
    EXPECT_EQ(off.stats.get("outliers"), 0.0);
    float hottest = 0.0f;
    for (float v : off.image.rgb) hottest = std::max(hottest, v);
    EXPECT_GT(hottest, 0.5f);
}

TEST(KdSampler, TinySubspacesSpendExactlyTheirBudgetInGenerations) {
    // Many small subspaces, most of their extended boxes outside the core: every
    // dart lies in leaf ∩ core, the generations spend exactly NT, none stalls.
    FnIntegrand f(spaceD(3), [](const float* p) { return p[0] * p[1]; });
    SamplerSettings s = small(16, 16, 4);
    s.u0 = 4;
    s.darts = 4;
    s.generations = 4;
    s.validate = true;
    RenderResult r = renderKdTree(f, s);
    EXPECT_EQ(r.stats.get("samples"), 16.0 * 16 * 4);
    EXPECT_EQ(r.stats.get("stalled"), 0.0);
    EXPECT_GE(r.stats.get("NDelta"), 4.0);
    EXPECT_GE(r.stats.get("generations"), 2.0);
}

TEST(KdSampler, DeterministicAcrossThreadsAndWaves) {
    FnIntegrand f(spaceD(3), [](const float* p) { return smooth(p, 3) + (p[0] > 0.5f + 0.1f * p[2] ? 0.3f : 0.0f); });
    SamplerSettings s = small(24, 24, 4);
    s.u0 = 8;
    std::vector<float> ref;
    double refHash = 0;
    // K = 512 with one subspace per wave: fewer trees than workers, so each
    // round's slots are thrown and traced by several workers (kd_rounds.cpp).
    for (int darts : {2, 512})
        for (int threads : {1, 2, 8})
            for (int wave : {0, 1}) {
                s.darts = darts;
                s.threads = threads;
                s.waveSubspaces = wave;
                RenderResult r = renderKdTree(f, s);
                if (wave == 1) { EXPECT_GT(r.stats.get("waves"), 1.0); }
                if (ref.empty()) {
                    ref = r.image.rgb;
                    refHash = r.stats.get("sample_hash");
                    continue;
                }
                EXPECT_EQ(r.stats.get("sample_hash"), refHash) << darts << " " << threads << " " << wave;
                ASSERT_EQ(std::memcmp(ref.data(), r.image.rgb.data(), ref.size() * 4), 0)
                    << darts << " " << threads << " " << wave;
            }
}

// Where the darts go does not depend on how the image is reconstructed: with
// Poisson tries a dart is spaced against the darts in the tree, so the tries
// must see the same darts whether the estimator is density (where one try
// would send darts straight to their pixels) or cells.
TEST(KdSampler, DartsDoNotDependOnTheEstimator) {
    FnIntegrand f(spaceD(3), [](const float* p) { return p[0] < 0.4f + 0.2f * p[2] ? 1.0f : 0.1f; });
    for (int tries : {1, 4}) {
        SamplerSettings s = small(24, 16, 6);
        s.dartTries = tries;
        s.steer = false;  // steering needs the density estimator's direct darts (kd_config.h)
        const RenderResult density = renderKdTree(f, s);
        s.reconstruction = Reconstruction::Cells;
        const RenderResult cells = renderKdTree(f, s);
        EXPECT_EQ(density.stats.get("rejected"), cells.stats.get("rejected")) << "tries " << tries;
        if (tries > 1) {
            EXPECT_GT(density.stats.get("rejected"), 0.0) << "the tries reject darts too close";
        }
        // The positions themselves (the hash orders direct darts differently, so
        // compare the spp AOV: where the darts landed, per pixel).
        EXPECT_EQ(density.image.aovs.at("spp"), cells.image.aovs.at("spp")) << "tries " << tries;
    }
}

TEST(KdSampler, MemoryBudgetIsRespected) {
    // Stored darts (two generations) need 1 MiB in several waves; direct ones
    // (the default) hold no samples, and need several waves at 160 KiB.
    FnIntegrand f(spaceD(3), [](const float* p) { return p[0]; });
    for (int G : {2, 1}) {
        SamplerSettings s = small(32, 32, 8);
        s.generations = G;
        s.memBytes = G == 2 ? std::size_t(1) << 20 : std::size_t(160) << 10;
        RenderResult r = renderKdTree(f, s);
        EXPECT_LE(r.stats.peakBytes, s.memBytes) << "generations " << G;
        EXPECT_GT(r.stats.get("waves"), 1.0) << "generations " << G;
    }
}

// Measurement (not part of the suite): --gtest_also_run_disabled_tests --gtest_filter=*Measure*
TEST(KdSampler, DISABLED_Measure) {
    for (int D : {3, 7}) {
        FnIntegrand f(spaceD(D), [D](const float* p) { return smooth(p, D); });
        SamplerSettings s;
        s.width = s.height = 128;
        s.spp = 16;
        RenderResult k = renderKdTree(f, s);
        RenderResult rr = renderRandom(f, s);
        std::printf("D=%d kdtree relMSE %.3e random relMSE %.3e peak %zu B (%.1f B/sample) NDelta %g waves %g rounds %g\n",
                    D, relMSE(k.image), relMSE(rr.image), k.stats.peakBytes, k.stats.get("bytes_per_sample"),
                    k.stats.get("NDelta"), k.stats.get("waves"), k.stats.get("rounds"));
        for (auto& [n, t] : k.stats.stageSeconds) std::printf("   %s %.3f s\n", n.c_str(), t);
        for (auto& [n, t] : rr.stats.stageSeconds) std::printf("   random %s %.3f s\n", n.c_str(), t);
    }
}

TEST(KdSampler, WithOneTryTheImageDoesNotDependOnTheDartsPerRound) {
    // A dart's position depends only on its plan entry and index, and darts are
    // inserted in index order (docs/sampler.md, "Generations"): K only batches.
    FnIntegrand f(spaceD(5), [](const float* p) { return p[0] < 0.4f + 0.2f * p[2] + 0.1f * p[3] ? 1.0f : 0.1f; });
    SamplerSettings s = small(24, 20, 8);
    std::vector<float> ref;
    double refHash = 0;
    double refSampleHash = 0;
    for (int K : {1, 7, 64, 0}) {  // 0: the plan's choice
        s.darts = K;
        RenderResult r = renderKdTree(f, s);
        EXPECT_EQ(r.stats.get("darts_per_round"), K > 0 ? double(K) : r.stats.get("darts_per_round"));
        if (ref.empty()) {
            ref = r.image.rgb;
            refHash = r.stats.get("position_hash");
            refSampleHash = r.stats.get("sample_hash");
            continue;
        }
        EXPECT_EQ(r.stats.get("position_hash"), refHash) << "K = " << K;
        EXPECT_EQ(r.stats.get("sample_hash"), refSampleHash) << "K = " << K;
        ASSERT_EQ(std::memcmp(ref.data(), r.image.rgb.data(), ref.size() * 4), 0) << "K = " << K;
    }
}

// --darts 0 (the default): with one try, the smallest power of two from 64
// that puts 16384 darts in a round's throw and trace dispatches (the smallest
// wave's subspaces × K), at most 1024; with Poisson tries, where K moves the
// darts, 64.
TEST(KdSampler, TheDefaultDartsPerRoundFillAGpuDispatch) {
    FnIntegrand f(spaceD(3), [](const float* p) { return p[0] < 0.5f + 0.1f * p[2] ? 1.0f : 0.2f; });
    for (int u0 : {4, 16, 64}) {
        SamplerSettings s = small(64, 48, 4);
        s.u0 = u0;
        const RenderResult r = renderKdTree(f, s);
        ASSERT_EQ(r.stats.get("waves"), 1.0) << "one wave: its subspaces are the smallest wave's";
        const double K = r.stats.get("darts_per_round"), perWave = r.stats.get("NDelta");
        EXPECT_EQ(std::exp2(std::round(std::log2(K))), K) << "a power of two: " << K;
        EXPECT_GE(K, 64.0);
        EXPECT_LE(K, 1024.0);
        if (K < 1024.0) {
            EXPECT_GE(K * perWave, 16384.0) << "u0 " << u0;
        }
        if (K > 64.0) {
            EXPECT_LT(K / 2.0 * perWave, 16384.0) << "u0 " << u0 << ": the smallest such K";
        }
    }
    SamplerSettings poisson = small(64, 48, 4);
    poisson.dartTries = 4;
    EXPECT_EQ(renderKdTree(f, poisson).stats.get("darts_per_round"), 64.0);
    // A --mem that K = 64 needs several waves for: a larger K would add waves,
    // or not fit at all, so the plan keeps K where the render still runs.
    // (MemoryBudgetIsRespected's render.)
    FnIntegrand ramp(spaceD(3), [](const float* p) { return p[0]; });
    SamplerSettings tight = small(32, 32, 8);
    tight.memBytes = std::size_t(160) << 10;
    const RenderResult t = renderKdTree(ramp, tight);
    EXPECT_LE(t.stats.peakBytes, tight.memBytes);
    EXPECT_GT(t.stats.get("waves"), 1.0);
    tight.darts = 64;
    EXPECT_EQ(renderKdTree(ramp, tight).stats.get("waves"), t.stats.get("waves"));
}

namespace {
// Counts which entry point the sampler took for each evaluation.
class CallCounter final : public FnIntegrand {
public:
    using FnIntegrand::FnIntegrand;
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        full += n;
        FnIntegrand::evaluate(p, n, out);
    }
    void evaluateRadiance(const float* p, std::size_t n, SampleValue* out) const override {
        radianceOnly += n;
        FnIntegrand::evaluate(p, n, out);
    }
    mutable std::atomic<std::size_t> full{0}, radianceOnly{0};
};
}  // namespace

// Stage 1's samples feed the leaf error, whose F_mot reads their velocity:
// evaluate(). Darts that go straight to their pixels (the default, steered or
// not) are read for their radiance only: evaluateRadiance(), which a scene
// answers without reprojecting the hit. Stored stage-2 samples (generations,
// kNN noise removal) keep evaluate().
TEST(KdSampler, DirectDartsAreEvaluatedWithoutMotionStageOneWithIt) {
    const int W = 24, H = 16, spp = 8;
    for (bool direct : {true, false}) {
        CallCounter f(spaceD(3), [](const float* p) { return p[0] < 0.4f + 0.2f * p[2] ? 1.0f : 0.0f; });
        SamplerSettings s = small(W, H, spp);
        if (!direct) s.generations = 2;
        RenderResult r = renderKdTree(f, s);
        const double NI = r.stats.get("NI"), NT = double(W) * H * spp;
        ASSERT_GT(NI, 0.0);
        if (direct) {
            EXPECT_EQ(double(f.full.load()), NI);
            EXPECT_EQ(double(f.radianceOnly.load()), NT - NI);
        } else {
            EXPECT_EQ(double(f.full.load()), NT);
            EXPECT_EQ(f.radianceOnly.load(), 0u);
        }
    }
}
