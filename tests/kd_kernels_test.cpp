// kd_kernels_test.cpp — each kd-tree kernel (shaders/kd_*.comp) against its C++
// twin (cpu_reference/kdtree/kd_*.cpp) on hand-made waves, bitwise, including
// edge-case inputs: NaN, ±0, ±inf, denormal and huge values, tiny and huge
// volumes, coincident samples, empty trees, zero budgets (DESIGN.md §5).
//
// Each test builds one input wave, runs the stage on both sides from the same
// input (CrosscheckBackend) and fails with the first differing array, record and
// field (formatWaveDifference) when any bit differs, or when a stage leaves a
// denormal in any float array of a wave whose inputs held none (DESIGN.md §5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "cpu_reference/kdtree/kd_wave.h"
#include "crosscheck/wave_crosscheck.h"
#include "sampler/validate_tree.h"
#include "kdar/error.h"
#include "vk_kdtree/vulkan_render_device.h"
#include "tracer/synthetic_scene.h"
#include "vulkan_fixture.h"

using namespace kdar;
using kdar::vk::test::VulkanTest;

namespace {

kd::KdParams baseParams(uint32_t D, uint32_t K, uint32_t u2) {
    kd::KdParams p{};
    p.ip = kd::uvec4(D, 7u, u2, K);
    p.iq = kd::uvec4(8u, 8u, KD_NONE, 0u);
    p.ir = kd::uvec4(16u, 12u, KD_KNN_LEAVES, 4u);  // stage 2: 4 generations
    p.fp = kd::vec4(0.6f, 3.0f, 4.0f, 1.0f);
    p.fq = kd::vec4(0.0f, 1.0f, 8.0f, 0.75f);  // adaptivity
    for (int d = 0; d < 8; ++d) p.scale[d] = 1.0f;
    p.scale[0] = 16.0f;
    p.scale[1] = 12.0f;
    return p;
}

struct TreeInput {
    float lo[8] = {}, hi[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    uint32_t budget = 0;
    std::vector<std::vector<float>> positions;   // D coordinates each
    std::vector<std::array<float, 6>> values;    // r g b depth vx vy
};

kd::Wave makeWave(const kd::KdParams& p, const std::vector<TreeInput>& trees) {
    std::vector<kd::TreeSpec> specs;
    for (std::size_t t = 0; t < trees.size(); ++t) {
        kd::TreeSpec sp;
        sp.subspace = uint32_t(t);
        sp.budget = trees[t].budget;
        sp.sampleCap = uint32_t(trees[t].positions.size()) + sp.budget + p.ip.w;
        sp.nodeCap = kd::nodeCapacity(sp.sampleCap, p.ip.z) + 2u * (p.ir.x + 2u) * (p.ir.y + 2u);  // + pixel cuts
        for (int d = 0; d < 8; ++d) {
            sp.rootLo[d] = sp.coreLo[d] = trees[t].lo[d];
            sp.rootHi[d] = sp.coreHi[d] = trees[t].hi[d];
        }
        sp.px0 = uint32_t(std::floor(trees[t].lo[0] * float(p.ir.x)));
        sp.py0 = uint32_t(std::floor(trees[t].lo[1] * float(p.ir.y)));
        sp.pw = std::max(1u, uint32_t(std::ceil(trees[t].hi[0] * float(p.ir.x))) - sp.px0);
        sp.ph = std::max(1u, uint32_t(std::ceil(trees[t].hi[1] * float(p.ir.y))) - sp.py0);
        specs.push_back(sp);
    }
    kd::Wave w;
    w.allocate(p, specs);
    kd::Kernels k = w.kernels();
    for (std::size_t t = 0; t < trees.size(); ++t)
        for (std::size_t i = 0; i < trees[t].positions.size(); ++i) {
            float pos[8] = {};
            for (std::size_t d = 0; d < trees[t].positions[i].size(); ++d) pos[d] = trees[t].positions[i][d];
            uint32_t s = w.addSample(uint32_t(t), pos, KD_S_OWN | KD_S_EVAL);
            const auto& v = trees[t].values[i];
            k.kdWriteValue(s, v[0], v[1], v[2], v[3], v[4], v[5]);
        }
    return w;
}

// A synthetic scene for the rounds' trace; every test's wave runs on it.
class KdKernels : public VulkanTest {
protected:
    // Runs build, rounds, noise and splat on both sides from the same input;
    // "" when every array is bit-identical after every stage, else the report.
    std::string crosscheck(kd::Wave w, const RenderSpace& space, const VulkanWaveOptions& options = {}) {
        SyntheticSceneOptions so;
        so.triangles = 60;
        so.spheres = 6;
        so.moving = space.has(Dim::Time);
        Scene scene = makeSyntheticScene(so);
        if (space.has(Dim::LensU)) scene.camera.lensRadius = 0.2f;
        auto dev = VulkanRenderDevice::onContext(*ctx, scene, space, int(w.params.ir.x), int(w.params.ir.y),
                                                 w.params.ip.y, options);
        CpuWaveBackend cpu(dev->stage1Integrand());
        CrosscheckBackend cross(cpu, dev->waveBackend());
        // Inputs may be denormal on purpose (positions of 1e-40); only a wave
        // that starts clean must stay clean.
        const bool cleanInput = sampler::denormalsIn(w, 1).empty();
        auto denormalAfter = [&](const char* stage) -> std::string {
            if (!cleanInput) return "";
            for (const sampler::DenormalAt& d : sampler::denormalsIn(w, 1)) return std::string(stage) + ": " + d.describe();
            return "";
        };
        try {
            std::string bad;
            cross.build(w);
            if (!(bad = denormalAfter("build")).empty()) return bad;
            cross.rounds(w);
            if (!(bad = denormalAfter("rounds")).empty()) return bad;
            cross.noise(w);
            if (!(bad = denormalAfter("noise")).empty()) return bad;
            cross.splat(w);
            if (!(bad = denormalAfter("splat")).empty()) return bad;
        } catch (const WaveDivergence& d) {
            return d.what();
        }
        last = std::move(w);
        lastTrace = dev->waveBackend().traceCounts();
        return "";
    }
    kd::Wave last;  // the device's wave after a clean crosscheck
    VulkanWaveBackend::TraceCounts lastTrace;  // its rounds' trace invocations
};

std::vector<float> uniformPoint(uint32_t D, uint32_t i, uint32_t stream) {
    std::vector<float> p(D);
    for (uint32_t d = 0; d < D; ++d) p[d] = kd::rngFloat(11u, stream, i, d);
    return p;
}

}  // namespace

TEST_F(KdKernels, BuildOfPlainTreesIsBitIdentical) {
  for (uint32_t G : {0u, 1u, 4u}) {  // 0: stage 1's loop (heap), else stage 2's generations
    kd::KdParams p = baseParams(2, 1, 4);
    p.ir.w = G;
    TreeInput a, b;
    a.hi[0] = 0.5f;
    b.lo[0] = 0.5f;
    for (uint32_t i = 0; i < 40; ++i) {
        std::vector<float> q = uniformPoint(2, i, 0);
        q[0] *= 0.5f;
        a.positions.push_back(q);
        a.values.push_back({float(i % 5), 0.5f, 0.25f, 2.0f, 0.0f, 0.0f});
        q[0] += 0.5f;
        b.positions.push_back(q);
        b.values.push_back({0.1f * float(i), 0.5f, 0.25f, 2.0f, 0.0f, 0.0f});
    }
    a.budget = 30;
    b.budget = 7;
    RenderSpace space = makeRenderSpace(false, false, false);
    EXPECT_EQ(crosscheck(makeWave(p, {a, b}), space), "") << "G = " << G;
    EXPECT_EQ(last.field(0, KT_OWN_DONE), 30u);
    EXPECT_EQ(last.field(1, KT_OWN_DONE), 7u);
  }
}

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();
const float kDenorm = 1.0e-40f;       // below FLT_MIN
const float kBelowOne = 0.99999994f;  // 0x3F7FFFFF, the largest coordinate

// A tree over [lo, hi)^D with n samples spread by the RNG, values from `value(i)`.
template <class F>
TreeInput spread(uint32_t D, uint32_t n, float lo, float hi, uint32_t budget, F value) {
    TreeInput t;
    for (uint32_t d = 0; d < 8; ++d) {
        t.lo[d] = d < D ? lo : 0.0f;
        t.hi[d] = d < D ? hi : 1.0f;
    }
    t.budget = budget;
    for (uint32_t i = 0; i < n; ++i) {
        std::vector<float> q = uniformPoint(D, i, 5);
        for (float& c : q) c = lo + c * (hi - lo);
        t.positions.push_back(q);
        t.values.push_back(value(i));
    }
    return t;
}

RenderSpace spaceOf(uint32_t D) {
    switch (D) {
        case 2: return makeRenderSpace(false, false, false);
        case 3: return makeRenderSpace(true, false, false);
        case 4: return makeRenderSpace(false, false, true);
        case 5: return makeRenderSpace(true, false, true);
        case 6: return makeRenderSpace(false, true, true);
        default: return makeRenderSpace(true, true, true);
    }
}

}  // namespace

// NaN and ±inf radiance, NaN depth and velocity, denormal, -0 and huge values:
// flagged, zeroed, removed and counted identically on both sides.
TEST_F(KdKernels, NonFiniteDenormalSignedZeroAndHugeValues) {
    for (uint32_t D : {2u, 5u, 7u}) {
        kd::KdParams p = baseParams(D, 4, 3);
        TreeInput t = spread(D, 96, 0.0f, 1.0f, 40, [](uint32_t i) -> std::array<float, 6> {
            switch (i % 8) {
                case 0: return {kNaN, 0.5f, 0.5f, 1.0f, 0.0f, 0.0f};
                case 1: return {kInf, 0.5f, 0.5f, kInf, kNaN, 1.0f};
                case 2: return {0.5f, -kInf, 0.5f, kNaN, 1.0f, kInf};
                case 3: return {kDenorm, kDenorm, -kDenorm, kDenorm, kDenorm, -kDenorm};
                case 4: return {-0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f};
                case 5: return {3.0e38f, 1.0e30f, 2.0e-38f, 1.0e-30f, 1.0e6f, -1.0e6f};
                default: return {0.25f * float(i % 5), 0.5f, 0.125f, 2.0f, 0.5f, -0.5f};
            }
        });
        EXPECT_EQ(crosscheck(makeWave(p, {t}), spaceOf(D)), "") << "D = " << D;
        EXPECT_EQ(last.field(0, KT_NONFINITE), 36u) << "D = " << D;  // 3 of every 8 initial samples
    }
}

// Coordinates at the ends of [0, 1) and denormal ones; coincident samples whose
// splits are refused and whose cells (the cells estimator) keep one sample, the
// rest counted dropped; the density estimator keeps them all.
TEST_F(KdKernels, ZeroDenormalAndLastCoordinatesAndCoincidentSamples) {
  for (bool cells : {false, true}) {
    kd::KdParams p = baseParams(3, 2, 2);
    if (cells) p.iq.w |= KD_FLAG_CELLS;
    TreeInput t;
    t.budget = 24;
    const float coords[] = {0.0f, kDenorm, 1.1754944e-38f, 0.5f, kBelowOne};
    for (float x : coords)
        for (float y : coords) {
            t.positions.push_back({x, y, x});
            t.values.push_back({x, y, 1.0f, 1.0f, 0.0f, 0.0f});
        }
    for (int i = 0; i < 12; ++i) {  // twelve samples at one point
        t.positions.push_back({0.25f, 0.75f, 0.5f});
        t.values.push_back({float(i), 1.0f, 1.0f, 1.0f, 0.0f, 0.0f});
    }
    EXPECT_EQ(crosscheck(makeWave(p, {t}), spaceOf(3)), "") << (cells ? "cells" : "density");
    // Dropped survivors: the leaf's excess over KD_LEAF_MAX (descriptor) plus the
    // coincident ones (counted in the pixel records, once each).
    uint32_t dropped = last.field(0, KT_DROPPED);
    for (std::size_t o = 0; o < last.sspp.size(); ++o) dropped += last.simg[o * KD_IMG_WORDS + KD_IMG_DROPPED];
    if (cells) {
        // The twelve at one point keep one cell: 11 dropped. A survivor of the
        // same leaf whose final cell the twelve's coincident medians cannot
        // split off (a dart placed there) is dropped with them: at most those.
        kd::Kernels k = last.kernels();
        const float at[3] = {0.25f, 0.75f, 0.5f};
        uint32_t sharing = 0;
        for (uint32_t n = 0; n < last.field(0, KT_NODE_COUNT); ++n) {
            if (last.nlink[size_t(n) * 4] != KD_NONE) continue;  // not a leaf
            uint32_t here = 0, others = 0;
            for (uint32_t q = last.nlink[size_t(n) * 4 + 1]; q != KD_NONE; q = last.snext[q]) {
                if (!k.kdSurvives(q)) continue;
                const bool same = std::memcmp(&last.spos[size_t(q) * KD_MAXD], at, sizeof(at)) == 0;
                (same ? here : others)++;
            }
            if (here > 0) {
                EXPECT_EQ(here, 12u) << "the twelve share one leaf";
                sharing = others;
            }
        }
        EXPECT_GE(dropped, 11u);
        EXPECT_LE(dropped, 11u + sharing);
    } else {
        EXPECT_EQ(dropped, 0u);
    }
  }
}

// Tiny volumes (boxes of 2^-20 per side in D = 7: 2^-140, below FLT_MIN) and
// huge scaled extents (scale 2^20 on x and y); empty trees and zero budgets.
TEST_F(KdKernels, TinyAndHugeVolumesEmptyTreesAndZeroBudgets) {
    kd::KdParams p = baseParams(7, 3, 4);
    p.scale[0] = p.scale[1] = 1048576.0f;
    auto plain = [](uint32_t i) -> std::array<float, 6> { return {0.1f * float(i % 9), 0.5f, 0.5f, 3.0f, 0.1f, 0.0f}; };
    TreeInput tiny = spread(7, 40, 0.5f, 0.5f + 9.5367432e-07f, 30, plain);
    TreeInput wide = spread(7, 40, 0.0f, 1.0f, 25, plain);
    TreeInput empty = spread(7, 0, 0.25f, 0.375f, 12, plain);
    TreeInput idle = spread(7, 20, 0.0f, 0.5f, 0, plain);
    EXPECT_EQ(crosscheck(makeWave(p, {tiny, wide, empty, idle}), spaceOf(7)), "");
    EXPECT_EQ(last.field(0, KT_OWN_DONE), 30u);
    EXPECT_EQ(last.field(2, KT_OWN_DONE), 12u);
    EXPECT_EQ(last.field(3, KT_OWN_DONE), 0u);
    // log2 volume of the tiny root, closed form: x, y span 2^-20 · 2^20 = 1, five dims 2^-20 each.
    EXPECT_EQ(last.nstat[last.field(0, KT_NODE_BASE) * 4 + 2], -100.0f);
}

// K = 64 darts per round and u2 = 1 (a split at every second sample) on several
// trees: the per-dart insert dispatches and the heap under pressure.
TEST_F(KdKernels, ManyDartsPerRoundAndSplitsAtEverySample) {
    kd::KdParams p = baseParams(4, 64, 1);
    auto v = [](uint32_t i) -> std::array<float, 6> { return {float(i % 3), 1.0f, 0.0f, 2.0f, 0.0f, 0.0f}; };
    std::vector<TreeInput> trees;
    for (int t = 0; t < 5; ++t) {
        TreeInput in = spread(4, 10u + 7u * uint32_t(t), 0.0f, 1.0f, 150u - 20u * uint32_t(t), v);
        in.lo[0] = 0.2f * float(t);
        in.hi[0] = 0.2f * float(t + 1);
        for (auto& q : in.positions) q[0] = in.lo[0] + q[0] * 0.2f;
        trees.push_back(in);
    }
    EXPECT_EQ(crosscheck(makeWave(p, trees), spaceOf(4)), "");
    for (int t = 0; t < 5; ++t) EXPECT_EQ(last.field(uint32_t(t), KT_OWN_DONE), 150u - 20u * uint32_t(t));
}

// The rounds trace the dart list (kd_trace_list.comp): one invocation per
// valid dart, dispatched indirectly, where the slots of a round are five
// trees x 64 and the trees run out of darts at different rounds. A round
// larger than one indirect dispatch (maxGroupsX 1: 8 to 32 slots) is listed
// in segments, one dispatch each: the same darts, the same bits.
TEST_F(KdKernels, TheTraceRunsOnlyTheValidDarts) {
    kd::KdParams p = baseParams(4, 64, 1);
    auto v = [](uint32_t i) -> std::array<float, 6> { return {float(i % 3), 1.0f, 0.0f, 2.0f, 0.0f, 0.0f}; };
    std::vector<TreeInput> trees;
    std::uint64_t darts = 0;
    for (int t = 0; t < 5; ++t) {
        TreeInput in = spread(4, 10u + 7u * uint32_t(t), 0.0f, 1.0f, 150u - 20u * uint32_t(t), v);
        in.lo[0] = 0.2f * float(t);
        in.hi[0] = 0.2f * float(t + 1);
        for (auto& q : in.positions) q[0] = in.lo[0] + q[0] * 0.2f;
        darts += in.budget;
        trees.push_back(in);
    }
    const kd::Wave input = makeWave(p, trees);
    EXPECT_EQ(crosscheck(input, spaceOf(4)), "");
    EXPECT_EQ(lastTrace.listedDarts, darts) << "one trace invocation per dart thrown";
    const std::uint64_t rounds = lastTrace.dispatches;
    EXPECT_GE(rounds, 3u) << "150 darts of a tree at 64 a round";
    VulkanWaveOptions small;
    small.maxGroupsX = 1;
    EXPECT_EQ(crosscheck(input, spaceOf(4), small), "");
    EXPECT_EQ(lastTrace.listedDarts, darts);
    EXPECT_GE(lastTrace.dispatches, 10u * rounds) << "320 slots a round in segments of 32 at most";
}

// Steered stage 2 (steer.h): direct darts in two generations, the second
// planned from the neighbours' luminance range (kd_gen_error), each pixel's
// sums normalised at the splat; trees that split pixels between them (in x and
// in the other dimensions), values with NaN and zero luminance among them.
TEST_F(KdKernels, SteeredGenerationsAreBitIdentical) {
    for (uint32_t D : {2u, 3u, 7u}) {
        kd::KdParams p = baseParams(D, 32, 8);
        p.iq = kd::uvec4(1u, 0u, D == 3u ? 2u : KD_NONE, KD_FLAG_DIRECT | KD_FLAG_STEER);
        p.ir.w = 2u;
        p.fq.w = 0.5f;
        auto v = [](uint32_t i) -> std::array<float, 6> {
            return {i % 11u == 0u ? kNaN : float(i % 5u) * 0.5f, float(i % 3u), 0.0f, 2.0f, 0.5f, 0.0f};
        };
        std::vector<TreeInput> trees;
        for (int t = 0; t < 3; ++t) {
            TreeInput in = spread(D, 12u, 0.0f, 1.0f, 16u * 12u * 6u / 3u, v);
            if (D == 2u) {  // three columns, the cuts inside pixels
                in.lo[0] = float(t) / 3.0f;
                in.hi[0] = float(t + 1) / 3.0f;
                for (auto& q : in.positions) q[0] = in.lo[0] + q[0] / 3.0f;
            } else {  // three slabs of the last dimension: every pixel in every tree
                in.lo[D - 1] = float(t) / 3.0f;
                in.hi[D - 1] = float(t + 1) / 3.0f;
                for (auto& q : in.positions) q[D - 1] = in.lo[D - 1] + q[D - 1] / 3.0f;
            }
            trees.push_back(in);
        }
        EXPECT_EQ(crosscheck(makeWave(p, trees), spaceOf(D)), "") << "D = " << D;
        for (int t = 0; t < 3; ++t) EXPECT_EQ(last.field(uint32_t(t), KT_GEN), 2u) << "two generations, D = " << D;
    }
}

// lavapipe's loop limit (65535 iterations per SIMD batch) would cut a dart's
// search short and give wrong bits silently; the kernels' probe turns that into
// a clear error. 4096 tries at rho = 1 in a D = 7 tree of one generation of 600
// darts: the later darts see hundreds of their own generation, every try is
// rejected, so the best-candidate pass searches 4096 times.
TEST_F(KdKernels, LavapipeLoopLimitIsAnErrorNotWrongBits) {
    if (!ctx->info().isLavapipe()) GTEST_SKIP() << "the loop limit is lavapipe's";
    kd::KdParams p = baseParams(7, 1, 8);
    p.iq.x = 4096;  // T tries
    p.fp.x = 1.0f;  // rho
    p.ir.w = 1;     // one generation: every dart is spaced against all earlier ones
    auto v = [](uint32_t i) -> std::array<float, 6> { return {float(i % 4), 1.0f, 1.0f, 2.0f, 0.0f, 0.0f}; };
    TreeInput t = spread(7, 20, 0.0f, 1.0f, 600, v);
    kd::Wave w = makeWave(p, {t});
    SyntheticSceneOptions so;
    Scene scene = makeSyntheticScene(so);
    auto dev = VulkanRenderDevice::onContext(*ctx, scene, spaceOf(7), 16, 12, 7);
    dev->waveBackend().build(w);
    try {
        dev->waveBackend().rounds(w);
        FAIL() << "no loop-limit error";
    } catch (const kdar::Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("kd_throw"), std::string::npos) << m;
        EXPECT_NE(m.find("loop limit"), std::string::npos) << m;
        EXPECT_NE(m.find("subspace 0"), std::string::npos) << m;
    }
}

// Dispatches longer than maxComputeWorkGroupCount are split (run.y = first
// index of the part): a limit of 2 groups splits every kd dispatch into many
// parts, and the wave still matches the CPU reference bit for bit.
TEST_F(KdKernels, DispatchesSplitAtTheGroupCountLimit) {
    kd::KdParams p = baseParams(3, 5, 2);
    auto v = [](uint32_t i) -> std::array<float, 6> { return {float(i % 5), 0.5f, 0.25f, 2.0f, 0.1f, 0.0f}; };
    std::vector<TreeInput> trees;
    for (int t = 0; t < 7; ++t) {
        TreeInput in = spread(3, 12u + uint32_t(t), 0.0f, 1.0f, 20u + 3u * uint32_t(t), v);
        in.lo[1] = float(t) / 7.0f;
        in.hi[1] = float(t + 1) / 7.0f;
        for (auto& q : in.positions) q[1] = in.lo[1] + q[1] * (in.hi[1] - in.lo[1]);
        trees.push_back(in);
    }
    VulkanWaveOptions o;
    o.maxGroupsX = 2;
    EXPECT_EQ(crosscheck(makeWave(p, trees), spaceOf(3), o), "");
    for (int t = 0; t < 7; ++t) EXPECT_EQ(last.field(uint32_t(t), KT_OWN_DONE), 20u + 3u * uint32_t(t));
}
