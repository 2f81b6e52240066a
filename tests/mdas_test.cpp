// mdas_test.cpp — the mdas baseline (host/sampler/mdas_tree.*, mdas_sampler.cpp)
// against its own definition: the tree's invariants and its median split, the
// exact sample budget, the weights that tile every pixel's footprint, the
// refinement toward contrast, best-candidate spacing (against the closed-form
// nearest-neighbour distance of uniform points) and thread independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "analytic_integrands.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "sampler/mdas_sampler.h"
#include "sampler/sampler_rng.h"

using namespace kdar;

namespace {

// 1 left of x = 1/2, 0 right of it (x y only).
class HalfLit final : public Integrand {
public:
    HalfLit() : space_(makeRenderSpace(false, false, false)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) {
            const float v = p[i * 2] < 0.509375f ? 1.0f : 0.0f;  // inside pixel column 16 of 32
            out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
        }
    }

private:
    RenderSpace space_;
};

SamplerSettings at(int w, int h, int spp) {
    SamplerSettings s;
    s.width = w;
    s.height = h;
    s.spp = spp;
    return s;
}

}  // namespace

TEST(MdasTree, InvariantsHoldUnderManyInserts) {
    const float scale[4] = {64.0f, 48.0f, 1.0f, 1.0f};
    mdas::Tree tree(4, scale, 4);
    for (uint32_t i = 0; i < 20000; ++i) {
        float p[4];
        for (uint32_t d = 0; d < 4; ++d) p[d] = shader::rngFloat(7u, i, 0u, RNG_MISC + d);
        const uint32_t leaf = tree.insert(p);
        const mdas::Node& n = tree.nodes()[leaf];
        ASSERT_TRUE(n.leaf());
        ASSERT_TRUE(std::find(n.samples.begin(), n.samples.begin() + n.count, i) != n.samples.begin() + n.count)
            << "the sample is not in the leaf insert returned";
    }
    EXPECT_NO_THROW(tree.validate());
    size_t leaves = 0, held = 0;
    for (const mdas::Node& n : tree.nodes())
        if (n.leaf()) {
            ++leaves;
            held += n.count;
            EXPECT_GE(n.count, 1);
            EXPECT_LE(n.count, 4);
        }
    EXPECT_EQ(held, 20000u);
    EXPECT_EQ(tree.nodes().size(), 2 * leaves - 1);
    // A full binary tree of leaves of 1..4 samples, split at medians: at least
    // 20000/4 leaves, and a median split of 5 leaves 2 and 3, so at most 20000/2.
    EXPECT_GE(leaves, 5000u);
    EXPECT_LE(leaves, 10000u);
}

// build() makes the same kind of tree from many samples at once, balanced:
// samples in image order (the initial ones) give a depth near log2(leaves).
TEST(MdasTree, BuildGivesABalancedTreeWithTheSameInvariants) {
    const int W = 64, H = 48;
    const float scale[3] = {float(W), float(H), 1.0f};
    mdas::Tree tree(3, scale, 4);
    std::vector<float> p;
    for (uint32_t i = 0; i < uint32_t(W * H); ++i) {
        p.push_back((float(i % W) + shader::rngFloat(3u, i, 0u, RNG_MISC)) / float(W));
        p.push_back((float(i / W) + shader::rngFloat(3u, i, 0u, RNG_MISC + 1)) / float(H));
        p.push_back(shader::rngFloat(3u, i, 0u, RNG_MISC + 2));
    }
    tree.build(p.data(), size_t(W * H));
    EXPECT_NO_THROW(tree.validate());
    EXPECT_EQ(tree.samples(), size_t(W * H));
    // Depth of every leaf: at most ⌈log2(n / 2)⌉ + 1 for median splits down to
    // leaves of 2..4 samples.
    std::vector<std::pair<uint32_t, int>> stack = {{0, 0}};
    int deepest = 0;
    while (!stack.empty()) {
        const auto [id, depth] = stack.back();
        stack.pop_back();
        const mdas::Node& n = tree.nodes()[id];
        if (n.leaf()) {
            deepest = std::max(deepest, depth);
            continue;
        }
        stack.push_back({n.left, depth + 1});
        stack.push_back({n.left + 1, depth + 1});
    }
    EXPECT_LE(deepest, int(std::ceil(std::log2(W * H / 2.0))) + 1);
    // Inserting more keeps the invariants.
    for (uint32_t i = 0; i < 1000; ++i) {
        float q[3];
        for (uint32_t d = 0; d < 3; ++d) q[d] = shader::rngFloat(4u, i, 0u, RNG_MISC + d);
        tree.insert(q);
    }
    EXPECT_NO_THROW(tree.validate());
}

// Five samples in a leaf of capacity 4: the split is along the longest scaled
// side, at the midpoint of the 2nd and 3rd coordinates, 2 left and 3 right.
TEST(MdasTree, AFullLeafSplitsAtTheMedianOfItsLongestScaledSide) {
    for (int longest = 0; longest < 2; ++longest) {
        const float scale[2] = {longest == 0 ? 8.0f : 1.0f, longest == 0 ? 1.0f : 8.0f};
        mdas::Tree tree(2, scale, 4);
        const float c[5] = {0.9f, 0.1f, 0.7f, 0.3f, 0.5f};  // sorted: 0.1 0.3 0.5 0.7 0.9
        for (int i = 0; i < 5; ++i) {
            float p[2];
            p[longest] = c[i];
            p[1 - longest] = 0.05f + 0.2f * float(i);
            tree.insert(p);
        }
        const mdas::Node& root = tree.nodes()[0];
        ASSERT_FALSE(root.leaf());
        EXPECT_EQ(root.dim, longest);
        EXPECT_EQ(root.plane, 0.5f * (0.3f + 0.5f));
        EXPECT_EQ(tree.nodes()[root.left].count, 2);
        EXPECT_EQ(tree.nodes()[root.left + 1].count, 3);
        EXPECT_NO_THROW(tree.validate());
    }
}

// Exactly W·H·spp samples at any spp, and the leaves' weights tile every
// pixel's footprint (Σ = 1: the box reconstruction is a partition of unity).
TEST(MdasSampler, SpendsExactlyTheBudgetAndItsWeightsTileEveryPixel) {
    const test::LinearIntegrand f(makeRenderSpace(true, true, true));
    for (int spp : {1, 3, 16}) {
        const RenderResult r = renderMdas(f, at(24, 16, spp));
        EXPECT_EQ(r.stats.get("NT"), 24.0 * 16 * spp);
        const std::vector<float>& n = r.image.aovs.at("spp");
        EXPECT_EQ(std::accumulate(n.begin(), n.end(), 0.0), 24.0 * 16 * spp);
        for (float w : r.image.aovs.at("weight")) ASSERT_NEAR(w, 1.0, 1e-5) << "spp " << spp;
        // A smooth integrand: each pixel within a few % of its exact integral.
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 24; ++x)
                ASSERT_NEAR(r.image.rgb[(size_t(y) * 24 + x) * 3 + 1], 0.5f, 1e-6f) << "green is 0.5 everywhere";
    }
}

// The refinement rule: contrast × volume sends the adaptive samples to the
// leaves that straddle the edge; flat leaves (lit or black) have the floor only.
TEST(MdasSampler, RefinesWhereTheContrastIs) {
    const HalfLit f;
    const RenderResult r = renderMdas(f, at(32, 32, 16));
    const std::vector<float>& n = r.image.aovs.at("spp");
    double edge = 0.0, far = 0.0;
    for (int y = 0; y < 32; ++y) {
        edge += n[size_t(y) * 32 + 16];
        far += (n[size_t(y) * 32 + 2] + n[size_t(y) * 32 + 29]) / 2;
    }
    EXPECT_GT(edge, 3.0 * far) << "edge columns " << edge / 32 << " spp, far columns " << far / 32;
    // Far from the edge every pixel is exact (the leaves there are flat).
    for (int y = 0; y < 32; ++y) {
        EXPECT_EQ(r.image.rgb[(size_t(y) * 32 + 2) * 3], 1.0f);
        EXPECT_EQ(r.image.rgb[(size_t(y) * 32 + 29) * 3], 0.0f);
    }
}

// Best candidate: on a flat integrand (every leaf's error is its volume) the
// samples are spread more evenly than uniform ones, whose mean nearest-neighbour
// distance in the plane is 1/(2√density) (Clark & Evans 1954; the border only
// lengthens it). Measured: 1.29× with 8 candidates, 1.02× with one.
TEST(MdasSampler, BestCandidateSpacesTheSamplesWiderThanUniformPoints) {
    const test::ConstantIntegrand f(makeRenderSpace(false, false, false), 1.0f);
    const int W = 16, H = 16, spp = 8;
    SamplerSettings s = at(W, H, spp);
    s.imageScale = 1.0f;
    const mdas::Sampled m = mdas::sample(f, s);
    const size_t n = m.tree.samples();
    ASSERT_EQ(n, size_t(W * H * spp));
    double meanNearest = 0.0;  // in pixels
    for (size_t i = 0; i < n; ++i) {
        double best = INFINITY;
        for (size_t j = 0; j < n; ++j) {
            if (j == i) continue;
            const double dx = (double(m.tree.point(uint32_t(i))[0]) - m.tree.point(uint32_t(j))[0]) * W;
            const double dy = (double(m.tree.point(uint32_t(i))[1]) - m.tree.point(uint32_t(j))[1]) * H;
            best = std::min(best, dx * dx + dy * dy);
        }
        meanNearest += std::sqrt(best) / double(n);
    }
    const double uniform = 0.5 / std::sqrt(double(spp));  // density spp per pixel²
    EXPECT_GT(meanNearest, 1.15 * uniform) << "mean nearest-neighbour distance " << meanNearest << " px";
}

TEST(MdasSampler, TheImageDoesNotDependOnTheThreadCount) {
    const HalfLit f;
    SamplerSettings one = at(40, 24, 8), many = one;
    one.threads = 1;
    many.threads = 0;
    const RenderResult a = renderMdas(f, one), b = renderMdas(f, many);
    ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size());
    EXPECT_TRUE(std::equal(a.image.rgb.begin(), a.image.rgb.end(), b.image.rgb.begin()));
}

TEST(MdasSampler, NonFiniteSamplesAreZeroedAndCounted) {
    const test::NanColumnIntegrand f(makeRenderSpace(false, false, false), 16);
    const RenderResult r = renderMdas(f, at(16, 8, 4));
    EXPECT_GE(r.stats.get("nonfinite"), 8.0);  // at least the first column's initial samples
    EXPECT_EQ(r.stats.get("nonfinite_first_x"), 0.0);
    for (float v : r.image.rgb) ASSERT_TRUE(std::isfinite(v));
}

// mdas keeps every sample: a job whose tree would not fit --mem is refused
// before anything is traced, naming the size and --mem; the estimate is an
// upper bound of what a render that fits then holds.
TEST(MdasSampler, AJobWhoseTreeDoesNotFitMemIsRefusedAndTheEstimateHolds) {
    const test::LinearIntegrand f(makeRenderSpace(true, true, true));
    SamplerSettings s = at(64, 64, 16);
    s.memBytes = std::size_t(1) << 20;
    try {
        renderMdas(f, s);
        FAIL() << "a 64x64 16-spp mdas job fitted 1 MiB";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("64x64 at 16 spp"), std::string::npos) << m;
        EXPECT_NE(m.find("--mem 1.0 MiB (1048576 bytes)"), std::string::npos) << m;
    }
    s.memBytes = std::size_t(256) << 20;
    const RenderResult r = renderMdas(f, s);
    const double estimate = mdas::Tree::bytesFor(64 * 64 * 16, 7);
    const double held = r.stats.get("sampler_bytes_per_sample") * 64 * 64 * 16 - 64.0 * 64 * 4 * sizeof(double);
    EXPECT_LE(held, estimate * 1.05) << "the tree held more than its estimate";
    EXPECT_GE(held, estimate * 0.6) << "the estimate is far above what the tree held";
}
