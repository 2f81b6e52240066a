// vulkan_trace_test.cpp — the trace kernel (VulkanTracePath) against the C++
// shared tracer, bitwise: every bundled scene, 50+ random synthetic scenes of
// D = 2..7, edge-case coordinates, batch splitting, the binding limit, and the
// thread-safe Vulkan integrand under the random sampler. Each expectation is
// bitwise equality of the two sides (crosscheck.h); the fixture fails on any
// validation message.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <set>
#include <thread>
#include <vector>

#include "crosscheck/crosscheck.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/gpu_scene.h"
#include "tracer/scene_integrand.h"
#include "tracer/synthetic_scene.h"
#include "tracer/trace_features.h"
#include "vk/message_log.h"
#include "vk_trace/vulkan_trace_path.h"
#include "vulkan_fixture.h"

using namespace kdar;
using kdar::vk::test::contains;
using kdar::vk::test::VulkanTest;

namespace {

std::vector<std::string> bundledScenes() {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(std::string(KDAR_SOURCE_DIR) + "/scenes"))
        if (e.path().extension() == ".pbrt") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

// Synthetic scene number i: seed i, motion / rotation / lens / area light from
// its bits, so that 64 scenes cover every D of 2..7 several times.
Scene syntheticScene(std::uint32_t i) {
    SyntheticSceneOptions o;
    o.seed = 1000 + i;
    o.triangles = 40 + int(i % 7) * 10;
    o.meshes = 1 + int(i % 3);
    o.spheres = 4 + int(i % 5) * 2;
    o.moving = (i & 1u) != 0;
    o.rotating = o.moving && (i & 8u) != 0;
    o.areaLight = (i & 2u) != 0;
    Scene s = makeSyntheticScene(o);
    if (i & 4u) {
        s.camera.lensRadius = 0.1f + 0.05f * float(i % 4);
        s.camera.focalDistance = 14.0f + float(i % 6);
    }
    return s;
}

float bitsToFloat(std::uint32_t b) {
    float f;
    std::memcpy(&f, &b, sizeof f);
    return f;
}

std::vector<SampleValue> cpuValues(const Scene& scene, const RenderSpace& space, int w, int h, std::uint32_t seed,
                                   const std::vector<float>& points) {
    auto cpu = makeSceneIntegrand(scene, space, TracerKind::Shared, w, h, seed);
    std::vector<SampleValue> v(points.size() / std::size_t(space.D()));
    cpu->evaluate(points.data(), v.size(), v.data());
    return v;
}

bool sameBits(const SampleValue& a, const SampleValue& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_F(VulkanTest, TraceBitIdenticalOnEveryBundledScene) {
    std::vector<std::string> scenes = bundledScenes();
    ASSERT_GE(scenes.size(), 5u);
    for (const std::string& path : scenes) {
        Scene scene = loadScene(path);
        RenderSpace space = deriveRenderSpace(scene);
        CrosscheckOptions o;  // 40×30, 4 spp
        o.seed = 7;
        CrosscheckReport r = crosscheckTrace(scene, space, o, *ctx);
        EXPECT_EQ(r.samples, 40u * 30u * 4u);
        EXPECT_GT(r.hits, r.samples / 4) << path << ": most camera rays should hit something";
        EXPECT_TRUE(r.identical()) << path << "\n" << formatCrosscheck(r);
        std::printf("%s: D=%d, %zu samples, %s; C++ %.0f samples/s, %s %.0f samples/s\n",
                    std::filesystem::path(path).filename().c_str(), r.D, r.samples,
                    r.identical() ? "bit-identical" : "DIFFERENT", r.samples / r.cpuSeconds, r.device.c_str(),
                    r.samples / r.gpuSeconds);
    }
}

TEST_F(VulkanTest, TraceBitIdenticalOnRandomSyntheticScenes) {
    std::set<int> dims;
    std::size_t total = 0;
    const std::uint32_t kScenes = 64;
    for (std::uint32_t i = 0; i < kScenes; ++i) {
        Scene scene = syntheticScene(i);
        RenderSpace space = deriveRenderSpace(scene);
        dims.insert(space.D());
        CrosscheckOptions o;
        o.width = 16;
        o.height = 12;
        o.spp = 2;
        o.seed = i * 7919u;
        CrosscheckReport r = crosscheckTrace(scene, space, o, *ctx);
        total += r.samples;
        EXPECT_GT(r.hits, 0u) << "synthetic scene " << i;
        EXPECT_TRUE(r.identical()) << "synthetic scene " << i << "\n" << formatCrosscheck(r);
    }
    EXPECT_EQ(dims, (std::set<int>{2, 3, 4, 5, 6, 7})) << "the scenes should cover D = 2..7";
    std::printf("%u synthetic scenes, %zu samples, D in 2..7\n", kScenes, total);
}

TEST_F(VulkanTest, TraceBitIdenticalOnEdgeCaseCoordinates) {
    // Every combination of {0, 0x3F7FFFFF (just below 1), 0.5} over all D
    // dimensions, then every pixel centre of a 40×30 image (other dims 0.5, 0, just below 1).
    const float below1 = bitsToFloat(0x3F7FFFFFu);
    const float values[3] = {0.0f, below1, 0.5f};
    const int W = 40, H = 30;
    std::vector<Scene> scenes;
    scenes.push_back(loadScene(std::string(KDAR_SOURCE_DIR) + "/scenes/default.pbrt"));
    scenes.push_back(syntheticScene(15));  // moving, rotating, lens, area light: D = 7
    scenes.push_back(syntheticScene(0));   // D = 2
    for (const Scene& scene : scenes) {
        RenderSpace space = deriveRenderSpace(scene);
        const int D = space.D();
        const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
        std::vector<float> points;
        int combos = 1;
        for (int d = 0; d < D; ++d) combos *= 3;
        for (int c = 0; c < combos; ++c)
            for (int d = 0, k = c; d < D; ++d, k /= 3) points.push_back(values[k % 3]);
        for (float other : values)
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    std::size_t at = points.size();
                    points.resize(at + std::size_t(D), other);
                    points[at + std::size_t(ix)] = (float(x) + 0.5f) / float(W);
                    points[at + std::size_t(iy)] = (float(y) + 0.5f) / float(H);
                }
        CrosscheckReport r = crosscheckPoints(scene, space, W, H, 3u, points, 0, *ctx);
        EXPECT_EQ(r.samples, std::size_t(combos + 3 * W * H));
        EXPECT_TRUE(r.identical()) << "D = " << D << "\n" << formatCrosscheck(r);
    }
}

TEST_F(VulkanTest, TraceSplitsBatchesWithoutChangingResults) {
    Scene scene = syntheticScene(7);
    RenderSpace space = deriveRenderSpace(scene);
    GpuScene g = buildGpuScene(scene, space, 40, 30, 5u);
    std::vector<float> points = randomSamplerPoints(space, 40, 30, 4, 5u);
    const std::size_t n = points.size() / std::size_t(space.D());
    std::vector<SampleValue> cpu = cpuValues(scene, space, 40, 30, 5u, points);

    VulkanTraceOptions byCount;
    byCount.maxBatch = 1000;  // 4800 samples: 5 batches, the last one short
    VulkanTracePath a(*ctx, g, byCount);
    // A binding limit of 64 KiB: 2048 results of 32 bytes per batch.
    VulkanTraceOptions byBytes;
    byBytes.maxBindingBytes = 64 * 1024;
    VulkanTracePath b(*ctx, g, byBytes);
    EXPECT_EQ(b.batchCapacity(), 2048u);
    std::vector<SampleValue> va(n), vb(n);
    a.evaluate(points.data(), n, va.data());
    b.evaluate(points.data(), n, vb.data());
    EXPECT_EQ(a.stats().batches, 5u);
    EXPECT_EQ(b.stats().batches, 3u);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < n; ++i) bad += !sameBits(cpu[i], va[i]) + !sameBits(cpu[i], vb[i]);
    EXPECT_EQ(bad, 0u);
    // Calls of different sizes reuse (and grow) the sample buffers.
    std::vector<SampleValue> vc(n);
    a.evaluate(points.data(), 10, vc.data());
    a.evaluate(points.data() + 10 * std::size_t(space.D()), n - 10, vc.data() + 10);
    for (std::size_t i = 0; i < n; ++i) bad += !sameBits(cpu[i], vc[i]);
    EXPECT_EQ(bad, 0u);
    a.evaluate(points.data(), 0, vc.data());  // nothing to do
}

// Radiance only (what the pixel samplers read: Integrand::evaluateRadiance):
// the device gives the C++ shared tracer's radiance-only bits, velocity 0,
// on a scene that moves (so the full evaluation's velocity is not 0).
TEST_F(VulkanTest, TraceRadianceOnlyMatchesTheCppTracerWithoutTheVelocity) {
    Scene scene = syntheticScene(15);  // moving, rotating, lens, area light: D = 7
    RenderSpace space = deriveRenderSpace(scene);
    GpuScene g = buildGpuScene(scene, space, 40, 30, 5u);
    std::vector<float> points = randomSamplerPoints(space, 40, 30, 2, 5u);
    const std::size_t n = points.size() / std::size_t(space.D());
    auto cpu = makeSceneIntegrand(scene, space, TracerKind::Shared, 40, 30, 5u);
    std::vector<SampleValue> full(n), cpuRadiance(n), gpuRadiance(n);
    cpu->evaluate(points.data(), n, full.data());
    cpu->evaluateRadiance(points.data(), n, cpuRadiance.data());
    VulkanTracePath path(*ctx, g);
    path.evaluate(points.data(), n, gpuRadiance.data(), false);
    std::size_t bad = 0, moving = 0;
    for (std::size_t i = 0; i < n; ++i) {
        bad += !sameBits(cpuRadiance[i], gpuRadiance[i]);
        moving += full[i].velocity[0] != 0.0f || full[i].velocity[1] != 0.0f;
        EXPECT_EQ(gpuRadiance[i].velocity[0], 0.0f);
        EXPECT_EQ(gpuRadiance[i].velocity[1], 0.0f);
    }
    EXPECT_EQ(bad, 0u);
    EXPECT_GT(moving, n / 50) << "the scene must move for the comparison to mean anything";
}

// The trace kernel is specialized for what its scene uses
// (shaders/tracer/features.h): with the scene's own features it gives the
// whole C++ integrand's bits; with features it needs left out it gives
// different ones, which shows that the specialization removes code (here the
// default scene's coated ball and its moving ball: their samples change, and
// only theirs can).
TEST_F(VulkanTest, TraceSpecializedForItsSceneKeepsTheBitsAndLeavingAFeatureOutChangesThem) {
    Scene scene = loadScene(std::string(KDAR_SOURCE_DIR) + "/scenes/default.pbrt");
    RenderSpace space = deriveRenderSpace(scene);
    GpuScene g = buildGpuScene(scene, space, 40, 30, 5u);
    const std::uint32_t own = traceFeatures(g);
    ASSERT_EQ(own & (TR_F_LAYERED | TR_F_MOTION), TR_F_LAYERED | TR_F_MOTION) << traceFeatureNames(own);
    std::vector<float> points = randomSamplerPoints(space, 40, 30, 2, 5u);
    const std::size_t n = points.size() / std::size_t(space.D());
    std::vector<SampleValue> cpu = cpuValues(scene, space, 40, 30, 5u, points);

    VulkanTracePath specialized(*ctx, g);
    VulkanTraceOptions without;
    without.traceFeatures = own & ~(TR_F_LAYERED | TR_F_MOTION);
    VulkanTracePath lacking(*ctx, g, without);
    std::vector<SampleValue> a(n), b(n);
    specialized.evaluate(points.data(), n, a.data());
    lacking.evaluate(points.data(), n, b.data());
    std::size_t bad = 0, colour = 0, moving = 0, stopped = 0;
    for (std::size_t i = 0; i < n; ++i) {
        bad += !sameBits(cpu[i], a[i]);
        colour += std::memcmp(cpu[i].rgb, b[i].rgb, sizeof cpu[i].rgb) != 0;
        const bool moves = cpu[i].velocity[0] != 0.0f || cpu[i].velocity[1] != 0.0f;
        moving += moves;
        stopped += moves && b[i].velocity[0] == 0.0f && b[i].velocity[1] == 0.0f;
    }
    EXPECT_EQ(bad, 0u) << "the kernel specialized for " << traceFeatureNames(own);
    EXPECT_GT(colour, n / 50) << "without layered materials the coated ball must shade differently";
    EXPECT_LT(colour, n / 2) << "only the coated and the moving ball's samples can change";
    ASSERT_GT(moving, 0u);
    EXPECT_EQ(stopped, moving) << "without motion every moving sample must lose its velocity";
}

TEST_F(VulkanTest, TraceRejectsSceneBufferAboveBindingLimit) {
    Scene scene = syntheticScene(3);
    RenderSpace space = deriveRenderSpace(scene);
    GpuScene g = buildGpuScene(scene, space, 40, 30, 0u);
    ASSERT_GT(g.instances.size() * sizeof(g.instances[0]), 1024u);
    VulkanTraceOptions o;
    o.maxBindingBytes = 1024;  // holds the 352-byte header, not the instances
    try {
        VulkanTracePath path(*ctx, g, o);
        FAIL() << "a scene buffer above the binding limit was accepted";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), "scene buffer 'scene instances'")) << e.what();
        EXPECT_TRUE(contains(e.what(), "maxStorageBufferRange")) << e.what();
    }
}

// Not the fixture: the integrand owns its own context. Its validation
// messages are counted process-wide.
TEST(VulkanIntegrand, RandomSamplerImageMatchesCppSharedTracerBitwise) {
    const std::size_t before = vk::MessageLog::processTotal();
    Scene scene = loadScene(std::string(KDAR_SOURCE_DIR) + "/scenes/default.pbrt");
    RenderSpace space = deriveRenderSpace(scene);
    std::string notice;
    {
        auto gpu = makeVulkanIntegrand(scene, space, 32, 24, 11u, vk::test::testDevicePreference(), &notice);
        ASSERT_TRUE(gpu) << notice;
        EXPECT_TRUE(contains(notice, "tracing on Vulkan device")) << notice;
        auto cpu = makeSceneIntegrand(scene, space, TracerKind::Shared, 32, 24, 11u);
        SamplerSettings s;
        s.width = 32;
        s.height = 24;
        s.spp = 3;
        s.seed = 11u;
        s.threads = 4;  // rows evaluated concurrently: the integrand serialises
        RenderResult a = renderRandom(*cpu, s);
        RenderResult b = renderRandom(*gpu, s);
        ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size());
        EXPECT_EQ(std::memcmp(a.image.rgb.data(), b.image.rgb.data(), a.image.rgb.size() * sizeof(float)), 0);

        // Direct concurrent calls on disjoint ranges.
        std::vector<float> points = randomSamplerPoints(space, 32, 24, 2, 11u);
        const std::size_t n = points.size() / std::size_t(space.D()), parts = 4;
        std::vector<SampleValue> want(n), got(n);
        cpu->evaluate(points.data(), n, want.data());
        std::vector<std::thread> threads;
        for (std::size_t t = 0; t < parts; ++t)
            threads.emplace_back([&, t] {
                std::size_t lo = n * t / parts, hi = n * (t + 1) / parts;
                gpu->evaluate(points.data() + lo * std::size_t(space.D()), hi - lo, got.data() + lo);
            });
        for (auto& th : threads) th.join();
        std::size_t bad = 0;
        for (std::size_t i = 0; i < n; ++i) bad += !sameBits(want[i], got[i]);
        EXPECT_EQ(bad, 0u);
    }
    EXPECT_EQ(vk::MessageLog::processTotal(), before) << "validation messages from the integrand's context";
}

TEST(VulkanIntegrand, CpuPreferenceGivesNoIntegrandAndAReason) {
    Scene scene = syntheticScene(0);
    std::string notice;
    auto none = makeVulkanIntegrand(scene, deriveRenderSpace(scene), 8, 8, 0u, vk::DevicePreference::Cpu, &notice);
    EXPECT_FALSE(none);
    EXPECT_FALSE(notice.empty());
}
