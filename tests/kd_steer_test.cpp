// kd_steer_test.cpp — stage 2 steered by the neighbours (shaders/kdtree/steer.h;
// generation.h's plan, insert.h kdInsertDirect, splat.h kdSteerNormalise) on
// the CPU reference, against what the design promises rather than against its
// own output: a pixel's darts follow its neighbours of the other checkerboard
// colour and never a value of its own colour (what keeps it unbiased), a stratum's darts are one Sobol sequence over both
// generations, each pixel the plain mean of its darts, and the error beside
// edges falls against the unsteered stage 2 and the sobol baseline. lavapipe
// runs the same kernels bit for bit (kd_kernels_test.cpp, SteeredGenerations...).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "cpu_reference/kdtree/kd_wave.h"
#include "cpu_reference/kdtree/kernels.h"
#include "kdar/analytic.h"
#include "kdar/convergence.h"
#include "kdar/sampler.h"
#include "kdar/wave_backend.h"

using namespace kdar;

namespace {

constexpr uint32_t kW = 16, kH = 16, kSpp = 16;

// x y only: a constant 0.25; with `spot` a value of 4.25 over the left 30 % of
// pixel (7, 7), with `feature` the same over pixel (2, 2).
class SpotIntegrand final : public Integrand {
public:
    SpotIntegrand(bool spot, bool feature)
        : spot_(spot), feature_(feature), space_(makeRenderSpace(false, false, false)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) {
            const float x = p[i * 2] * float(kW), y = p[i * 2 + 1] * float(kH);
            const bool in = (spot_ && x >= 7.0f && x < 7.3f && y >= 7.0f && y < 8.0f) ||
                            (feature_ && x >= 2.0f && x < 2.3f && y >= 2.0f && y < 3.0f);
            const float v = in ? 4.25f : 0.25f;
            out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
        }
    }

private:
    bool spot_, feature_;
    RenderSpace space_;
};

// One tree over the whole kW × kH image, steered, with `flags` added (e.g. KD_FLAG_DIRECT_KEEP),
// 8 stage-1 samples of value 0.25 (the same in every run, so the plans of
// generation 1 are equal; outside the core's count, so the spp AOV counts the
// darts alone), kSpp darts per pixel.
kd::Wave steeredWave(uint32_t extraFlags = 0u, bool steer = true, uint32_t stage1Flags = KD_S_EVAL) {
    kd::KdParams p{};
    p.ip = kd::uvec4(2u, 5u, 8u, 64u);
    p.iq = kd::uvec4(1u, 0u, KD_NONE, KD_FLAG_DIRECT | (steer ? KD_FLAG_STEER : 0u) | extraFlags);
    p.ir = kd::uvec4(kW, kH, KD_KNN_LEAVES, steer ? 2u : 1u);
    p.fp = kd::vec4(0.6f, 3.0f, 4.0f, 1.0f);
    p.fq = kd::vec4(0.0f, 1.0f, 8.0f, 0.5f);
    for (int d = 0; d < 8; ++d) p.scale[d] = 1.0f;
    p.scale[0] = float(kW);
    p.scale[1] = float(kH);
    kd::TreeSpec sp;
    sp.budget = kW * kH * kSpp;
    sp.sampleCap = 8u + 1u + ((extraFlags & KD_FLAG_DIRECT_KEEP) != 0u ? sp.budget + p.ip.w : 0u);
    sp.nodeCap = kd::nodeCapacity(9u, p.ip.z) + 2u * (kW + 2u) * (kH + 2u);
    for (int d = 0; d < 8; ++d) {
        sp.rootLo[d] = sp.coreLo[d] = 0.0f;
        sp.rootHi[d] = sp.coreHi[d] = 1.0f;
    }
    sp.px0 = sp.py0 = 0;
    sp.pw = kW;
    sp.ph = kH;
    kd::Wave w;
    w.allocate(p, {sp});
    kd::Kernels k = w.kernels();
    for (uint32_t i = 0; i < 8; ++i) {
        const float pos[8] = {(float(i % 4) + 0.5f) / 4.0f, (float(i / 4) + 0.25f) / 2.0f};
        const uint32_t s = w.addSample(0, pos, stage1Flags);
        k.kdWriteValue(s, 0.25f, 0.25f, 0.25f, 1.0f, 0.0f, 0.0f);
    }
    return w;
}

kd::Wave render(const Integrand& f, uint32_t extraFlags = 0u, bool steer = true, uint32_t stage1Flags = KD_S_EVAL) {
    kd::Wave w = steeredWave(extraFlags, steer, stage1Flags);
    CpuWaveBackend cpu(f);
    cpu.build(w);
    cpu.rounds(w);
    cpu.noise(w);
    cpu.splat(w);
    return w;
}

uint32_t sppAt(const kd::Wave& w, uint32_t x, uint32_t y) { return w.sspp[size_t(y) * kW + x]; }

}  // namespace

// The spot changes the values of pixel (7, 7) only. Its 4 neighbours then see
// contrast and take a large part of generation 2; no pixel of the spot's own
// colour on the checkerboard, (7, 7) itself included, takes one dart more or
// less: their counts depend on the other colour's values alone, so their means
// stay unbiased. (The feature at (2, 2), in both renders, keeps the rest of
// the image's contrast the same.) Without steering the neighbours gain nothing.
TEST(KdSteer, NeighboursSteerAPixelAndItsOwnValuesDoNot) {
    const kd::Wave before = render(SpotIntegrand(false, true)), spot = render(SpotIntegrand(true, true));
    const kd::Wave alone = render(SpotIntegrand(true, false));
    uint64_t total = 0;
    for (uint32_t p = 0; p < kW * kH; ++p) total += spot.sspp[p];
    EXPECT_EQ(total, uint64_t(kW) * kH * kSpp) << "the budget is spent exactly";
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x)
            if ((x + y) % 2 == 0) {
                EXPECT_EQ(sppAt(spot, x, y), sppAt(before, x, y)) << "the spot's values moved the darts of (" << x
                                                                   << ", " << y << "), of its own colour";
            }
    for (uint32_t k = 1; k < 9; k += 2) {  // the 4 neighbours
        const uint32_t x = 6 + k % 3, y = 6 + k / 3;
        EXPECT_GE(sppAt(spot, x, y), 4 * sppAt(before, x, y)) << "neighbour (" << x << ", " << y << ")";
        EXPECT_GE(sppAt(before, 1 + k % 3, 1 + k / 3), 2 * kSpp) << "the feature's neighbour " << k;
        // KD_STEER_CAP: alone in the image, the spot's neighbours would share half of
        // their colour's generation 2 (128 darts each); capped, each takes at most 6
        // times its volume's share (kSpp / 2), renormalised by the shares' sum (>= 1 - a = 0.5).
        EXPECT_LE(sppAt(alone, x, y), kSpp / 2 + KD_STEER_CAP * kSpp) << "neighbour (" << x << ", " << y << ")";
        EXPECT_GE(sppAt(alone, x, y), 4 * kSpp) << "neighbour (" << x << ", " << y << ")";
    }
    EXPECT_LT(sppAt(spot, 13, 12), kSpp) << "far pixels of the neighbours' colour gave darts to the contrast";
    const kd::Wave unsteered = render(SpotIntegrand(true, true), 0u, false);
    for (uint32_t k = 0; k < 9; ++k)
        EXPECT_LE(sppAt(unsteered, 6 + k % 3, 6 + k / 3), 2 * kSpp) << "stage 1 alone does not see the spot";
}

// With every pixel given the same share (no contrast), a pixel's 16 darts are
// the first 16 points of one scrambled Sobol sequence: 8 from generation 1,
// then points 8..15 in generation 2. Together they are a (0, 4, 2)-net, so each
// of the pixel's 16 columns holds exactly one dart (a second sequence, or the
// same 8 points again, would not), and the pixel is their plain mean.
TEST(KdSteer, APixelsDartsAreOneSobolSequenceAndItsValueTheirMean) {
    const kd::Wave w = render(SpotIntegrand(false, false), KD_FLAG_DIRECT_KEEP);
    std::vector<std::set<uint32_t>> columns(kW * kH);
    std::vector<uint32_t> darts(kW * kH, 0);
    for (uint32_t s = 0; s < w.field(0, KT_SAMPLE_COUNT); ++s) {
        if ((w.sflag[s] & KD_S_DIRECT) == 0u) continue;
        const float x = w.spos[size_t(s) * KD_MAXD] * float(kW), y = w.spos[size_t(s) * KD_MAXD + 1] * float(kH);
        const uint32_t px = uint32_t(x), py = uint32_t(y), p = py * kW + px;
        columns[p].insert(uint32_t((x - float(px)) * 16.0f));
        darts[p]++;
    }
    for (uint32_t p = 0; p < kW * kH; ++p) {
        ASSERT_EQ(darts[p], kSpp) << "pixel " << p;
        EXPECT_EQ(columns[p].size(), kSpp) << "pixel " << p << ": its darts do not stratify x";
        const uint32_t* rec = &w.simg[size_t(p) * KD_IMG_WORDS];
        float num, den;
        std::memcpy(&num, &rec[2 * KD_ACC_NUM], 4);
        std::memcpy(&den, &rec[2 * KD_ACC_DEN], 4);
        const double v = std::ldexp(double(num), int32_t(rec[2 * KD_ACC_NUM + 1]));
        const double d = std::ldexp(double(den), int32_t(rec[2 * KD_ACC_DEN + 1]));
        EXPECT_EQ(d, 1.0) << "the weight of a whole pixel is its volume";
        EXPECT_NEAR(v / d, 0.25, 1e-7) << "pixel " << p;
    }
}

// Closed-form cases at 64 × 64, 16 spp, 6 seeds: against the exact pixel means,
// the steered stage 2 has well under the error of the unsteered one and of the
// sobol baseline where the error is beside edges (measured 0.3–0.6 of the
// unsteered one: docs/sampler.md, "Steering"), and stays unbiased there.
TEST(KdSteer, EdgesGetLessErrorThanWithoutSteeringAndThanSobol) {
    for (const char* name : {"moving-edge", "penumbra", "edge-7d", "zero-beside-lit"}) {
        SCOPED_TRACE(name);
        const analytic::AnalyticIntegrand c = analytic::makeCase(name, 64, 64);
        SamplerSettings off;
        off.steer = false;
        const auto kd = samplerByName("kdtree"), sobol = samplerByName("sobol");
        const analytic::Convergence steered = analytic::measure(c, "kdtree", kd, SamplerSettings{}, 16, 6);
        const analytic::Convergence unsteered = analytic::measure(c, "kdtree", kd, off, 16, 6);
        const analytic::Convergence baseline = analytic::measure(c, "sobol", sobol, SamplerSettings{}, 16, 6);
        EXPECT_LT(steered.relMSE, 0.75 * unsteered.relMSE);
        EXPECT_LT(steered.relMSE, 0.75 * baseline.relMSE);
        EXPECT_LT(std::abs(steered.meanZ()), 5.0);
        EXPECT_LT(std::abs(steered.bandZ()), 5.0);
    }
}

// Exactly unbiased, not only within a few seeds' noise: a plan normalised over
// all the strata of a tree let a pixel's values move its own count through its
// neighbours' shares, and 1000 seeds put the 7-D edge's image mean 7.9 standard
// errors low (-0.027 % of its energy) at 48 x 40, 4 spp. With each colour of
// the checkerboard planned from the other colour alone it is within noise.
TEST(KdSteer, TheImageMeanHasNoBiasOverFourHundredSeeds) {
    const analytic::AnalyticIntegrand c = analytic::makeCase("edge-7d", 48, 40);
    SamplerSettings s;
    s.seed = 40000;
    const analytic::Convergence r = analytic::measure(c, "kdtree", samplerByName("kdtree"), s, 4, 400);
    EXPECT_LT(std::abs(r.meanZ()), 4.0) << "image mean " << r.meanImage << " vs the truth " << r.meanTruth;
}

namespace {
// 0.25 left of pixel column 8, 0.75 from it on; NaN in pixel column `nanColumn`.
class EdgeIntegrand final : public Integrand {
public:
    explicit EdgeIntegrand(int nanColumn) : nanColumn_(nanColumn), space_(makeRenderSpace(false, false, false)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) {
            const int x = int(p[i * 2] * float(kW));
            const float v = x == nanColumn_ ? std::nanf("") : x < 8 ? 0.25f : 0.75f;
            out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
        }
    }

private:
    int nanColumn_;
    RenderSpace space_;
};

double accumulator(const kd::Wave& w, uint32_t p, uint32_t i) {
    const uint32_t* rec = &w.simg[size_t(p) * KD_IMG_WORDS];
    float m;
    std::memcpy(&m, &rec[2 * i], 4);
    return std::ldexp(double(m), int32_t(rec[2 * i + 1]));
}
}  // namespace

// A steered pixel with a finite dart is its darts' mean alone (splat.h
// kdSplatPixel): no walk of the tree, so stage 1's samples (0.25 here, in the
// tree) add no fallback to it; its cover is its volume and its error AOV the
// log2 error that planned its generation 2, log2 contrast + log2 volume (0:
// a pixel is 1 × 1 in scaled units here): (0.75 − 0.25)/(0.75 + 0.25) = 1/2
// for the columns beside the edge (7 and 8, whose 4 neighbours straddle it at
// 16 spp), none (KD_LOG2_ZERO) elsewhere. A pixel whose darts were all
// NaN still takes the walk: its fallback is stage 1's 0.25 over its cell
// (the stage-1 samples are the tree's own here, so they survive into cells).
TEST(KdSteer, PixelsWithDartsAreTheirDartsMeanAloneAndTheRestFallBack) {
    const kd::Wave w = render(EdgeIntegrand(3), 0u, true, KD_S_EVAL | KD_S_OWN);
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            SCOPED_TRACE(testing::Message() << "pixel (" << x << ", " << y << ")");
            const uint32_t p = y * kW + x;
            EXPECT_NEAR(accumulator(w, p, KD_ACC_COVER), 1.0, 1e-6);
            const double fb = accumulator(w, p, KD_ACC_FB);
            if (x == 3) {
                EXPECT_EQ(accumulator(w, p, KD_ACC_DEN), 0.0) << "every dart was NaN";
                EXPECT_NEAR(fb, 0.25, 1e-6) << "the fallback: stage 1's value over the pixel";
                continue;
            }
            EXPECT_EQ(fb, 0.0) << "the cells were walked";
            EXPECT_NEAR(accumulator(w, p, KD_ACC_NUM) / accumulator(w, p, KD_ACC_DEN), x < 8 ? 0.25 : 0.75, 1e-7);
            const double err = accumulator(w, p, KD_ACC_ERR);
            // Columns 2 and 4 see the NaN column's empty records only on one side: no contrast either.
            if (x == 7 || x == 8) EXPECT_NEAR(err, -1.0, 1e-4);
            else EXPECT_LE(err, -1e8);
        }
}
