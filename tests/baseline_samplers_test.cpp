// baseline_samplers_test.cpp — the sobol and stratified baselines against
// their defining properties, measured on the points they actually hand to the
// integrand: Sobol dimensions 0 and 1 a (0, m, 2)-net and every dimension
// stratified at spp = 2^m, with and without the per-pixel Owen scramble;
// stratified's cells filled once per group; both unbiased and both far below
// random's error on a smooth integrand, as quasi-Monte Carlo theory says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>
#include <vector>

#include "analytic_integrands.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "sampler/sobol.h"
#include "sampler/stratified.h"

using namespace kdar;

namespace {

// Records every point it is asked to evaluate (value 0).
class RecordingIntegrand : public Integrand {
public:
    explicit RecordingIntegrand(RenderSpace space) : space_(std::move(space)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        std::lock_guard<std::mutex> lock(m_);
        points_.insert(points_.end(), p, p + n * space_.D());
        for (std::size_t i = 0; i < n; ++i) out[i] = SampleValue{{0.0f, 0.0f, 0.0f}, 1.0f, {0.0f, 0.0f}};
    }
    // Point i's coordinates; order is the driver's (rows may interleave).
    const std::vector<float>& points() const { return points_; }

private:
    RenderSpace space_;
    mutable std::mutex m_;
    mutable std::vector<float> points_;
};

RenderSpace space7() { return makeRenderSpace(true, true, true); }

// Whether the n points (coordinates a, b in [0,1)) put exactly one point in
// every elementary interval [i/2^k, (i+1)/2^k) × [j/2^(m-k), (j+1)/2^(m-k)).
bool isZeroNet(const std::vector<double>& a, const std::vector<double>& b, int m) {
    const size_t n = size_t(1) << m;
    for (int k = 0; k <= m; ++k) {
        std::vector<int> count(n, 0);
        for (size_t i = 0; i < n; ++i) {
            const size_t ia = size_t(a[i] * double(size_t(1) << k)), ib = size_t(b[i] * double(size_t(1) << (m - k)));
            if (++count[(ia << (m - k)) | ib] > 1) return false;
        }
    }
    return true;
}

bool isStratified(const std::vector<double>& a, size_t cells) {
    std::vector<int> count(cells, 0);
    for (double v : a)
        if (++count[size_t(v * double(cells))] > 1) return false;
    return a.size() == cells;
}

// The points of a 1×1 render (x and y are then the in-pixel offsets, exactly),
// one vector per dimension.
std::vector<std::vector<double>> onePixelPoints(SamplerRenderFn render, int spp, uint32_t seed) {
    RecordingIntegrand f(space7());
    SamplerSettings s;
    s.width = s.height = 1;
    s.spp = spp;
    s.seed = seed;
    s.threads = 1;
    render(f, s);
    std::vector<std::vector<double>> dims(7);
    for (size_t i = 0; i < f.points().size(); ++i) dims[i % 7].push_back(f.points()[i]);
    return dims;
}

}  // namespace

TEST(SobolSequence, DimensionsZeroAndOneAreAZeroNetAndEveryDimensionIsStratified) {
    for (int m = 0; m <= 12; ++m) {
        std::vector<std::vector<double>> d(sobol::kDims);
        for (uint32_t i = 0; i < (1u << m); ++i)
            for (int k = 0; k < sobol::kDims; ++k) d[k].push_back(double(sobol::sample(i, k)) / 4294967296.0);
        EXPECT_TRUE(isZeroNet(d[0], d[1], m)) << "m " << m;
        for (int k = 0; k < sobol::kDims; ++k) EXPECT_TRUE(isStratified(d[k], size_t(1) << m)) << "dim " << k << " m " << m;
    }
    // Dimension 0 is van der Corput: the bit-reversed index.
    for (uint32_t i : {1u, 2u, 3u, 6u, 1000u, 0x80000001u}) EXPECT_EQ(sobol::sample(i, 0), sobol::reverseBits(i));
}

// shaders/lds.h computes the direction numbers by the recurrence as it goes;
// sobol.h derives them with its own loop (and the first ones are Joe & Kuo's
// published values): point 2^k of each dimension is its v_k, and any point is
// the XOR of the v_k of its set bits.
TEST(SobolSequence, TheSharedRecurrenceGivesJoeKuosDirectionNumbers) {
    const uint32_t joeKuoDim2[8] = {0x80000000u, 0xC0000000u, 0x60000000u, 0x90000000u,
                                    0xE8000000u, 0x5C000000u, 0x8E000000u, 0xC5000000u};
    for (int k = 0; k < 8; ++k) EXPECT_EQ(sobol::kDirections[2][k], joeKuoDim2[k]) << k;
    for (int d = 0; d < sobol::kDims; ++d)
        for (int k = 0; k < 32; ++k) EXPECT_EQ(sobol::sample(1u << k, d), sobol::kDirections[d][k]) << d << " " << k;
    for (uint32_t i : {3u, 5u, 1000u, 123456789u, 0xFFFFFFFFu})
        for (int d = 0; d < sobol::kDims; ++d) {
            uint32_t x = 0;
            for (int k = 0; k < 32; ++k)
                if ((i >> k) & 1u) x ^= sobol::kDirections[d][k];
            EXPECT_EQ(sobol::sample(i, d), x) << i << " " << d;
        }
}

TEST(SobolSequence, OwenScrambleIsANestedPermutationOfTheDigits) {
    // Nested: points sharing their first k digits still share them after the
    // scramble (and the scramble is a bijection of the 2^k prefixes).
    for (uint32_t seed : {1u, 0xdeadbeefu, 12345u}) {
        for (int k : {1, 4, 8}) {
            std::set<uint32_t> images;
            for (uint32_t prefix = 0; prefix < (1u << k); ++prefix) {
                const uint32_t a = prefix << (32 - k), b = a | ((1u << (32 - k)) - 1u);
                const uint32_t sa = sobol::owenScramble(a, seed) >> (32 - k), sb = sobol::owenScramble(b, seed) >> (32 - k);
                EXPECT_EQ(sa, sb) << "seed " << seed << " k " << k << " prefix " << prefix;
                images.insert(sa);
            }
            EXPECT_EQ(images.size(), size_t(1) << k);
        }
        EXPECT_NE(sobol::owenScramble(0u, seed), sobol::owenScramble(0u, seed + 1u)) << "the seed changes the points";
    }
}

TEST(SobolSampler, EachPixelsPointsAreAScrambledZeroNetAndStratified) {
    for (uint32_t seed : {0u, 7u, 123456u})
        for (int m : {0, 2, 5, 8}) {
            const auto d = onePixelPoints(renderSobol, 1 << m, seed);
            ASSERT_EQ(d[0].size(), size_t(1) << m);
            EXPECT_TRUE(isZeroNet(d[0], d[1], m)) << "x y, seed " << seed << " m " << m;
            for (int k = 0; k < 7; ++k) EXPECT_TRUE(isStratified(d[k], size_t(1) << m)) << "dim " << k << " m " << m;
            if (m >= 2) {
                EXPECT_NE(d[0][1], 0.5) << "scrambled: point 1 is not van der Corput's 1/2";
            }
        }
    // Seeds give different point sets.
    EXPECT_NE(onePixelPoints(renderSobol, 4, 1)[0], onePixelPoints(renderSobol, 4, 2)[0]);
}

TEST(StratifiedSampler, LayoutAndPermutation) {
    EXPECT_EQ(stratified::columnsFor(1), 1u);
    EXPECT_EQ(stratified::columnsFor(12), 3u);
    EXPECT_EQ(stratified::columnsFor(16), 4u);
    EXPECT_EQ(stratified::columnsFor(7), 1u);
    EXPECT_EQ(stratified::columnsFor(4096), 64u);
    for (uint32_t n : {1u, 2u, 3u, 7u, 16u, 100u, 1000u})
        for (uint32_t key : {0u, 1u, 0x9e3779b9u}) {
            std::set<uint32_t> seen;
            for (uint32_t i = 0; i < n; ++i) seen.insert(stratified::permute(i, n, key));
            EXPECT_EQ(seen.size(), n) << "a bijection of 0.." << n - 1 << ", key " << key;
            EXPECT_LT(*seen.rbegin(), n);
        }
    // The jittered coordinate stays in its cell and below 1.
    EXPECT_EQ(stratified::inCell(3, 0.0f, 4), 0.75f);
    EXPECT_LT(stratified::inCell((1u << 24) - 1u, 0.99999994f, 1u << 24), 1.0f);
}

TEST(StratifiedSampler, EveryGroupFillsItsCellsOncePerPixel) {
    for (int spp : {1, 4, 6, 7, 16, 64})
        for (uint32_t seed : {0u, 99u}) {
            const auto d = onePixelPoints(renderStratified, spp, seed);
            const uint32_t nx = stratified::columnsFor(uint32_t(spp)), ny = uint32_t(spp) / nx;
            // Groups of the 7-D space: (x, y), t, (u, v), (ls, lt).
            for (auto [a, b] : {std::pair{0, 1}, std::pair{3, 4}, std::pair{5, 6}}) {
                std::set<std::pair<int, int>> cells;
                for (int i = 0; i < spp; ++i) cells.insert({int(d[a][i] * nx), int(d[b][i] * ny)});
                EXPECT_EQ(cells.size(), size_t(spp)) << "group " << a << " spp " << spp;
            }
            EXPECT_TRUE(isStratified(d[2], size_t(spp))) << "t, spp " << spp;
            // Padding: the groups are permuted independently (not the same cell order).
            if (spp >= 16) {
                int same = 0;
                for (int i = 0; i < spp; ++i) same += int(d[0][i] * nx) == int(d[3][i] * nx);
                EXPECT_LT(same, spp) << "x and u strata in lock step";
            }
        }
}

// Both baselines are unbiased (image mean of the linear integrand within a few
// standard errors over seeds), and on this smooth integrand their error is far
// below random's at equal spp: stratification removes the linear part's
// variance (random's per-pixel variance is that of x + 2y + ...).
TEST(BaselineSamplers, UnbiasedAndFarBelowRandomOnASmoothIntegrand) {
    const test::LinearIntegrand f(space7());
    const int W = 8, H = 8, spp = 64, seeds = 6;
    auto relMse = [&](SamplerRenderFn render, double& meanZ) {
        double mse = 0.0;
        std::vector<double> means;
        for (int k = 0; k < seeds; ++k) {
            SamplerSettings s;
            s.width = W;
            s.height = H;
            s.spp = spp;
            s.seed = uint32_t(1000 + k);
            const RenderResult r = render(f, s);
            double mean = 0.0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const double t = f.pixelIntegral(x, y, W, H), v = r.image.rgb[size_t(y * W + x) * 3];
                    mse += (v - t) * (v - t) / (t * t);
                    mean += v - t;
                }
            means.push_back(mean / (W * H));
        }
        double m = 0.0, var = 0.0;
        for (double v : means) m += v / seeds;
        for (double v : means) var += (v - m) * (v - m) / (seeds - 1);
        meanZ = var > 0.0 ? m / std::sqrt(var / seeds) : (m == 0.0 ? 0.0 : 1e9);
        return mse / (seeds * W * H);
    };
    double zr = 0, zs = 0, zt = 0;
    const double random = relMse(renderRandom, zr), sobol = relMse(renderSobol, zs), strat = relMse(renderStratified, zt);
    EXPECT_LT(std::abs(zr), 5.0);
    EXPECT_LT(std::abs(zs), 5.0);
    EXPECT_LT(std::abs(zt), 5.0);
    EXPECT_LT(sobol, 0.1 * random) << "sobol " << sobol << " random " << random;
    EXPECT_LT(strat, 0.5 * random) << "stratified " << strat << " random " << random;
}

TEST(BaselineSamplers, AreFoundByName) {
    for (const std::string& n : samplerNames()) EXPECT_NE(samplerByName(n), nullptr) << n;
    EXPECT_EQ(samplerByName("sobol"), &renderSobol);
    try {
        samplerByName("halton");
        ADD_FAILURE() << "an unknown sampler was found";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("stratified"), std::string::npos) << e.what();
    }
}

namespace {

// White (luminance 1) where the sample's x offset in its pixel is below 1/2,
// black elsewhere: a Bernoulli(1/2) sample per draw for the random sampler.
class CoinIntegrand : public Integrand {
public:
    CoinIntegrand(RenderSpace space, int W) : space_(std::move(space)), W_(W) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) {
            const double u = double(p[i * space_.D()]) * W_;
            const float v = u - std::floor(u) < 0.5 ? 1.0f : 0.0f;
            out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
        }
    }

private:
    RenderSpace space_;
    int W_;
};

}  // namespace

// The "variance" AOV is s²/n of the pixel's luminance: for Bernoulli(1/2)
// draws its expectation is exactly 1/(4n); a constant has none.
TEST(PixelSamplers, VarianceAovEstimatesTheVarianceOfThePixelMean) {
    const int W = 32, H = 32, spp = 16;
    SamplerSettings s;
    s.width = W;
    s.height = H;
    s.spp = spp;
    const CoinIntegrand coin(makeRenderSpace(false, false, false), W);
    const RenderResult r = renderRandom(coin, s);
    double mean = 0.0;
    for (float v : r.image.aovs.at("variance")) mean += v / (W * H);
    EXPECT_NEAR(mean, 0.25 / spp, 0.15 * 0.25 / spp);
    const test::ConstantIntegrand flat(makeRenderSpace(false, false, false), 0.7f);
    for (SamplerRenderFn render : {SamplerRenderFn(renderRandom), SamplerRenderFn(renderSobol), SamplerRenderFn(renderStratified)}) {
        const RenderResult constant = render(flat, s);
        for (float v : constant.image.aovs.at("variance")) ASSERT_EQ(v, 0.0f);
        s.spp = 1;
        const RenderResult single = render(coin, s);
        for (float v : single.image.aovs.at("variance")) ASSERT_EQ(v, 0.0f) << "one sample: no estimate";
        s.spp = spp;
    }
}

// mitchell spends exactly W·H·spp samples, puts its extra samples where the
// contrast is (an edge's pixels take more than the flat ones), gives every
// pixel exactly spp on a flat image (none flagged: the rest is spread evenly,
// and the image is then the sobol one, bit for bit), and shows the bias of
// image-plane adaptivity: a line thinner than its base rate resolves is lost.
TEST(BaselineSamplers, MitchellSpendsTheBudgetOnContrastAndIsBiasedOnThinFeatures) {
    const int W = 16, H = 16, spp = 16;
    SamplerSettings s;
    s.width = W;
    s.height = H;
    s.spp = spp;
    // An edge at x = 1/2: contrast in columns 7 and 8 (and their neighbours).
    struct Edge : Integrand {
        RenderSpace sp = makeRenderSpace(false, false, false);
        const RenderSpace& space() const override { return sp; }
        void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
            for (std::size_t i = 0; i < n; ++i) {
                const float v = p[i * 2] < 0.5f ? 1.0f : 0.0f;
                out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
            }
        }
    } edge;
    const RenderResult r = renderMitchell(edge, s);
    const std::vector<float>& n = r.image.aovs.at("spp");
    double total = 0.0;
    for (float v : n) total += v;
    EXPECT_EQ(total, double(W) * H * spp) << "every sample of the budget, no more";
    EXPECT_EQ(r.stats.get("NT"), double(W) * H * spp);
    EXPECT_GT(n[8 * W + 7], float(spp)) << "the edge pixel gets more";
    EXPECT_EQ(n[8 * W + 0], float(spp / 4)) << "a flat pixel keeps the base rate";

    const test::ConstantIntegrand flat(makeRenderSpace(false, false, false), 0.3f);
    const RenderResult m = renderMitchell(flat, s), sob = renderSobol(flat, s);
    for (float v : m.image.aovs.at("spp")) ASSERT_EQ(v, float(spp));
    EXPECT_EQ(m.image.rgb, sob.image.rgb);
    EXPECT_EQ(m.stats.get("flagged_pixels"), 0.0);

    // A vertical line 1/64 px wide in every fourth column, value 64 (pixel mean
    // 1 in those columns): the base rate of 1 sample mostly misses it, so most
    // of its pixels are never flagged and stay 0.
    s.spp = 4;
    struct Line : Integrand {
        RenderSpace sp = makeRenderSpace(false, false, false);
        const RenderSpace& space() const override { return sp; }
        void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
            for (std::size_t i = 0; i < n; ++i) {
                const double u = double(p[i * 2]) * 16.0;
                const bool on = int(u) % 4 == 0 && u - std::floor(u) < 1.0 / 64.0;
                const float v = on ? 64.0f : 0.0f;
                out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
            }
        }
    } line;
    double mitchellEnergy = 0.0, sobolEnergy = 0.0;
    for (uint32_t seed = 0; seed < 8; ++seed) {
        s.seed = seed;
        const RenderResult m = renderMitchell(line, s), q = renderSobol(line, s);
        for (float v : m.image.rgb) mitchellEnergy += v;
        for (float v : q.image.rgb) sobolEnergy += v;
    }
    const double truth = 8.0 * 3 * (W / 4) * H;  // 8 seeds × 3 channels × lit pixels × mean 1
    EXPECT_NEAR(sobolEnergy / truth, 1.0, 0.25) << "unbiased";
    EXPECT_LT(mitchellEnergy / truth, 0.9) << "image-plane adaptivity loses the thin line";
}
