// kd_random_crosscheck_test.cpp — the Vulkan kd-tree path against the CPU
// reference on 216 randomized small configurations, every stage of every wave
// bitwise (crosscheckRender: stage-1 values, build, rounds, noise, splat
// arrays, final image). Each configuration draws, from a fixed seed:
//   render space D = 2..7 (moving shapes → t, lens → u v, area light → ls lt),
//   resolution 3..24 × 2..16, spp 1..6, K ∈ 1..64, u2 ∈ 1..16,
//   rho at both ends of its range and in between, T tries 1..16, knn 0..16,
//   omega 0..1 and u0 2..64 (one to dozens of subspaces: tiny and uneven budgets),
//   waves of 1..3 subspaces or from memBytes (256 MiB .. 64 KiB), border
//   extension on or off.
// A failure prints the configuration and the first difference (formatRenderCrosscheck).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include "crosscheck/render_crosscheck.h"
#include "kdar/error.h"
#include "scene/derive_space.h"
#include "tracer/synthetic_scene.h"
#include "vk_kdtree/vulkan_render_device.h"
#include "vulkan_fixture.h"

using namespace kdar;
using kdar::vk::test::VulkanTest;

namespace {

// Deterministic draws: splitmix64.
struct Draw {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    int in(int lo, int hi) { return lo + int(next() % std::uint64_t(hi - lo + 1)); }
    template <class T, std::size_t N>
    T pick(const T (&v)[N]) { return v[next() % N]; }
};

struct Config {
    bool moving = false, lens = false, light = false;
    SamplerSettings s;
    std::string describe(int D) const {
        return fmt::format("D={} (t={} lens={} light={}) {}x{} spp={} K={} u2={} rho={} T={} knn={} omega={} u0={} "
                           "waves={} mem={} ext={} seed={}",
                           D, moving, lens, light, s.width, s.height, s.spp, s.darts, s.u2, s.rho, s.dartTries,
                           s.knn, s.omega, s.u0, s.waveSubspaces, s.memBytes, s.borderExtension, s.seed);
    }
};

Config drawConfig(int index) {
    Draw r{0x6B64617200000000ull + std::uint64_t(index)};
    Config c;
    const int features = index % 8;  // every feature combination equally often
    c.moving = features & 1;
    c.lens = features & 2;
    c.light = features & 4;
    SamplerSettings& s = c.s;
    s.width = r.in(3, 24);
    s.height = r.in(2, 16);
    s.spp = r.in(1, 6);
    const int darts[] = {1, 1, 2, 3, 4, 7, 8, 16, 31, 64};
    s.darts = r.pick(darts);
    s.u2 = r.in(1, 16);
    const float rhos[] = {0.05f, 0.5f, 0.6f, 0.75f, 1.0f};
    s.rho = r.pick(rhos);
    s.dartTries = r.in(1, 16);
    s.knn = r.in(0, 16);
    const double omegas[] = {0.0, 0.25, 0.5, 1.0};
    s.omega = r.pick(omegas);
    const int u0s[] = {2, 2, 3, 4, 6, 8, 64};
    s.u0 = r.pick(u0s);
    s.waveSubspaces = r.in(0, 3);
    // The tightest budget still holds one subspace of any configuration here (a
    // budget below that is refused: Extremes.MemoryBudgetBelowOneSubspaceIsRefused...).
    const std::size_t mems[] = {std::size_t(256) << 20, std::size_t(1) << 20, std::size_t(512) << 10};
    s.memBytes = r.pick(mems);
    s.borderExtension = r.in(0, 3) != 0;
    s.seed = std::uint32_t(r.next());
    s.threads = 2;
    return c;
}

class KdRandomCrosscheck : public VulkanTest {};

}  // namespace

TEST_F(KdRandomCrosscheck, TwoHundredSixteenConfigurationsAreBitIdentical) {
    const int kConfigs = 216;
    int dims[8] = {};
    std::size_t waves = 0, subspaces = 0;
    for (int i = 0; i < kConfigs; ++i) {
        Config c = drawConfig(i);
        SyntheticSceneOptions so;
        so.triangles = 40;
        so.meshes = 2;
        so.spheres = 5;
        so.moving = c.moving;
        so.rotating = c.moving && (i % 3 == 0);
        so.areaLight = c.light;
        so.seed = std::uint32_t(i + 1);
        Scene scene = makeSyntheticScene(so);
        if (c.lens) {
            scene.camera.lensRadius = 0.3f;
            scene.camera.focalDistance = 18.0f;
        }
        c.s.lensRadius = scene.camera.lensRadius;
        c.s.focalDistance = scene.camera.focalDistance;
        const RenderSpace space = deriveRenderSpace(scene);
        ASSERT_EQ(space.D(), 2 + int(c.moving) + 2 * int(c.lens) + 2 * int(c.light)) << c.describe(space.D());
        dims[space.D()]++;
        auto dev = VulkanRenderDevice::onContext(*ctx, scene, space, c.s.width, c.s.height, c.s.seed);
        RenderCrosscheckOptions o;
        o.traceSamples = 0;  // the trace kernel has its own tests; stage 1 re-traces its samples
        RenderCrosscheck r = crosscheckRender(scene, space, c.s, *dev, o);
        ASSERT_TRUE(r.identical()) << "config " << i << ": " << c.describe(space.D()) << "\n"
                                   << formatRenderCrosscheck(r);
        waves += r.waves;
        subspaces += std::size_t(r.subspaces);
    }
    for (int D = 2; D <= 7; ++D) EXPECT_GT(dims[D], 0) << "no configuration with D = " << D;
    EXPECT_GT(waves, std::size_t(kConfigs)) << "no configuration had several waves";
    EXPECT_GT(subspaces, 2 * std::size_t(kConfigs)) << "too few multi-subspace configurations";
    std::printf("%d configurations, %zu subspaces, %zu waves, D histogram: 2:%d 3:%d 4:%d 5:%d 6:%d 7:%d\n", kConfigs, subspaces, waves, dims[2],
                dims[3], dims[4], dims[5], dims[6], dims[7]);
}

// maxStorageBufferRange: work too large for one binding is split into more
// waves, never refused, and the image does not change (a binding limit of
// 48 KiB stands in for lavapipe's 128 MiB).
TEST_F(KdRandomCrosscheck, ArraysLargerThanOneBindingAreSplitIntoWaves) {
    SyntheticSceneOptions so;
    so.moving = true;
    Scene scene = makeSyntheticScene(so);
    const RenderSpace space = deriveRenderSpace(scene);
    SamplerSettings s;
    s.width = 48;
    s.height = 32;
    s.spp = 4;
    s.u0 = 8;
    s.darts = 4;
    VulkanWaveOptions small;
    small.maxBindingBytes = 48 << 10;
    auto dev = VulkanRenderDevice::onContext(*ctx, scene, space, s.width, s.height, s.seed, small);
    ASSERT_EQ(dev->waveBackend().maxBufferBytes(), 48u << 10);
    RenderResult split = renderKdTree(dev->stage1Integrand(), s, dev->waveBackend());
    RenderResult whole = renderKdTree(dev->stage1Integrand(), s);  // CPU reference, no binding limit
    EXPECT_GT(split.stats.get("waves"), whole.stats.get("waves"));
    EXPECT_GE(split.stats.get("waves"), 4.0);
    EXPECT_FALSE(firstImageDifference(whole.image, split.image).has_value());
    // One subspace larger than a binding (one stage-1 leaf for all 6144 samples:
    // 196 KiB of positions) is refused with the sizes named.
    SamplerSettings one = s;
    one.u0 = 1 << 16;
    try {
        renderKdTree(dev->stage1Integrand(), one, dev->waveBackend());
        FAIL() << "no error for a subspace beyond the binding limit";
    } catch (const kdar::Error& e) {
        EXPECT_NE(std::string(e.what()).find("49152 bytes"), std::string::npos) << e.what();
    }
}
