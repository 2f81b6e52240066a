// accuracy_shadow_test.cpp — the accuracy shadow (SamplerSettings::accuracyShadow,
// host/sampler/accuracy_shadow.h; docs/limits.md, "Float error, measured by the
// accuracy shadow") bounds the float error of every stage of the kd-tree sampler
// at the extremes: the closed-form integrands of analytic_integrands.h at radiance
// 1e-30 … 3e38, D = 2 and 7, every parameter at both ends of its range, and
// hand-made D = 7 trees with leaves down to 2^-140 of the space. Each case
// asserts that no item exceeds its a-priori bound and that each quantity's
// largest relative error stays below the ceiling docs/limits.md states; and
// the shadow can fail: a backend that perturbs one value is caught, named by
// the item it changed. Labels "extremes;cpu".
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analytic_integrands.h"
#include "kd_parameter_extremes.h"
#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "kdar/wave_backend.h"
#include "run_cli.h"
#include "sampler/accuracy_shadow.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::ConstantIntegrand;
using kdar::test::LinearIntegrand;

namespace {

RenderSpace spaceD(int D) {
    if (D == 2) return makeRenderSpace(false, false, false);
    if (D == 3) return makeRenderSpace(true, false, false);
    return makeRenderSpace(true, true, true);
}

SamplerSettings settings(int W, int H, int spp) {
    SamplerSettings s;
    s.width = W;
    s.height = H;
    s.spp = spp;
    s.seed = 7;
    s.u0 = 16;  // several subspaces: waves, borders
    s.accuracyShadow = true;
    return s;
}

// Depth and velocity that vary over the space (F_dep and F_mot of Eq. 7–8), a
// value 1 + x, and a miss (depth +inf) in the last tenth of y.
class DepthMotionIntegrand : public Integrand {
public:
    explicit DepthMotionIntegrand(RenderSpace space) : space_(std::move(space)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        const int D = space_.D();
        for (std::size_t i = 0; i < n; ++i) {
            const float* s = p + i * D;
            const float depth = s[1] > 0.9f ? INFINITY : 0.5f + 20.0f * s[0] * s[0];
            out[i] = SampleValue{{1.0f + s[0], 0.25f, s[1]}, depth, {40.0f * s[1], -3.0f * s[0]}};
        }
    }

private:
    RenderSpace space_;
};

std::string table(const AccuracyReport& r) { return formatAccuracyTable(r); }

// Every row within its bounds, and each (stage, quantity) below its ceiling.
// The ceilings are docs/limits.md's table "Float error, measured by the accuracy shadow".
const std::map<std::string, double>& ceilings() {
    static const std::map<std::string, double> c = {
        {"setup/gamma(D/2+1)", 0x1p-22},   {"setup/pi^(D/2)", 0x1p-22},        {"setup/unit ball", 0x1p-22},
        {"stage1/log2 volume", 0x1p-15},   {"stage1/leaf error", 0x1p-14},     {"stage1/f~", 0x1p-16},
        {"stage1/radius^2", 0x1p-16},      {"border/radius", 0x1p-16},         {"plan/leaf error", 0x1p-14},
        {"plan/f~", 0x1p-16},              {"plan/core log2 volume", 0x1p-15}, {"plan/radius^2", 0x1p-16},
        {"darts/weight", 0x1p-20},         {"darts/part volume", 0x1p-8},      {"tree/log2 volume", 0x1p-15},
        {"splat/cell cover", 0x1p-11},     {"splat/fallback weight", 0x1p-11}, {"splat/accumulator", 0x1p-15},
        {"image/pixel value", 0x1p-16},    {"image/weight sum", 0x1p-20},
    };
    return c;
}

void expectWithinBounds(const AccuracyReport& r, const std::string& what) {
    ASSERT_TRUE(r.enabled) << what;
    EXPECT_EQ(r.overBound(), 0u) << what << "\n" << table(r);
    for (const AccuracyRow& row : r.rows) {
        const std::string key = row.stage + "/" + row.quantity;
        const auto it = ceilings().find(key);
        ASSERT_NE(it, ceilings().end()) << key;
        EXPECT_LE(row.maxRel, it->second) << what << ": " << key << " at " << row.whereRel << "\n" << table(r);
    }
}

void expectRows(const AccuracyReport& r, const std::vector<std::string>& keys, const std::string& what) {
    for (const std::string& k : keys) {
        const auto slash = k.find('/');
        const AccuracyRow* row = r.find(k.substr(0, slash), k.substr(slash + 1));
        ASSERT_NE(row, nullptr) << what << ": no row " << k << "\n" << table(r);
        EXPECT_GT(row->count, 0u) << what << ": " << k;
    }
}

const std::vector<std::string> kEveryRenderRow = {
    "setup/gamma(D/2+1)", "setup/unit ball", "stage1/log2 volume", "stage1/leaf error", "stage1/radius^2",
    "border/radius",      "plan/core log2 volume", "plan/radius^2", "darts/weight",
    "tree/log2 volume", "splat/accumulator", "image/pixel value", "image/weight sum"};
// Without steering only: the plan's leaf errors (steered, generation 1 goes by
// volume and generation 2 by the neighbours' contrast), and the splat's walk
// of the cells (steered, only pixels without a finite dart take it).
const std::vector<std::string> kUnsteeredRows = {"plan/leaf error", "splat/cell cover"};

// Prints the table of a case when KDAR_SHADOW_PRINT is set (docs/limits.md's numbers).
void maybePrint(const std::string& what, const AccuracyReport& r) {
    if (std::getenv("KDAR_SHADOW_PRINT")) std::printf("== %s\n%s", what.c_str(), table(r).c_str());
}

}  // namespace

// The shadow only reads: image, samples and every figure but its own are the
// same bits with it on and off.
TEST(AccuracyShadow, OnOrOffTheRenderIsBitIdentical) {
    // Also at a --mem that needs several waves: the records the shadow keeps come
    // on top of --mem, so the waves (and any refusal) are the same with it.
    for (bool tight : {false, true}) {
        for (int D : {2, 7}) {
            const LinearIntegrand f(spaceD(D));
            SamplerSettings s = settings(48, 32, 8);
            s.accuracyShadow = false;
            if (tight) {  // the largest --mem (in steps of 16 KiB) that needs two waves or more
                for (s.memBytes = std::size_t(1) << 20; s.memBytes > (std::size_t(64) << 10); s.memBytes -= 16 << 10) {
                    try {
                        if (renderKdTree(f, s).stats.get("waves") > 1.0) break;
                    } catch (const MemoryBudgetError&) {
                        break;
                    }
                }
            }
            const RenderResult off = renderKdTree(f, s);
            s.accuracyShadow = true;
            const RenderResult on = renderKdTree(f, s);
            EXPECT_FALSE(off.stats.accuracy.enabled);
            EXPECT_TRUE(on.stats.accuracy.enabled);
            ASSERT_EQ(off.image.rgb.size(), on.image.rgb.size());
            EXPECT_EQ(std::memcmp(off.image.rgb.data(), on.image.rgb.data(), off.image.rgb.size() * sizeof(float)), 0);
            for (const char* aov : {"weight", "spp", "error", "subspace"})
                EXPECT_EQ(off.image.aovs.at(aov), on.image.aovs.at(aov)) << aov;
            EXPECT_EQ(off.stats.get("sample_hash"), on.stats.get("sample_hash"));
            EXPECT_EQ(off.stats.get("waves"), on.stats.get("waves")) << "--mem " << s.memBytes;
            if (tight) {
                EXPECT_GT(off.stats.get("waves"), 1.0) << "D " << D;
            }
        }
    }
}

// The closed-form integrands at ordinary settings: every stage is measured and
// within its bounds.
TEST(AccuracyShadow, ClosedFormCasesAreWithinTheirBounds) {
    for (int D : {2, 3, 7}) {
        const LinearIntegrand lin(spaceD(D));
        const ConstantIntegrand con(spaceD(D), 0.5f);
        const DepthMotionIntegrand dm(spaceD(D));
        for (const Integrand* f : {static_cast<const Integrand*>(&lin), static_cast<const Integrand*>(&con),
                                   static_cast<const Integrand*>(&dm)}) {
            for (bool steer : {true, false}) {
                SamplerSettings s = settings(16, 12, 16);
                s.steer = steer;
                if (f == &dm) {  // F_dep on (D = 7 has a lens): focus at 4, 0.05 lens, 100 px per tangent
                    s.lensRadius = 0.05f;
                    s.focalDistance = 4.0f;
                    s.pixelsPerTangent = 100.0f;
                }
                const std::string what = "D " + std::to_string(D) +
                                         (f == &lin ? " linear" : f == &con ? " constant" : " depth/motion") +
                                         (steer ? "" : " unsteered");
                const RenderResult r = renderKdTree(*f, s);
                maybePrint(what, r.stats.accuracy);
                expectRows(r.stats.accuracy, kEveryRenderRow, what);
                if (!steer) expectRows(r.stats.accuracy, kUnsteeredRows, what);
                expectWithinBounds(r.stats.accuracy, what);
            }
        }
    }
}

// Radiance at both ends of the accumulators' range and near FLT_MAX.
TEST(AccuracyShadow, RadianceExtremesAreWithinTheirBounds) {
    for (float c : {FLT_MIN, 1e-30f, 1e30f, 3e38f})
        for (int D : {2, 7}) {
            char text[32];
            std::snprintf(text, sizeof text, "%g", double(c));
            const std::string what = std::string("constant ") + text + " D " + std::to_string(D);
            const ConstantIntegrand f(spaceD(D), c);
            const RenderResult r = renderKdTree(f, settings(12, 8, 8));
            maybePrint(what, r.stats.accuracy);
            expectWithinBounds(r.stats.accuracy, what);
            const AccuracyRow* px = r.stats.accuracy.find("image", "pixel value");
            ASSERT_NE(px, nullptr);
            EXPECT_EQ(px->nearZero, 0u) << what << ": every pixel compared relatively";
        }
}

// 1e30 beside 1e-30 in one image, the boundary inside a pixel column (13 pixels
// wide): records that sum terms 60 decades apart, levels far from the median.
TEST(AccuracyShadow, HdrStripesAreWithinTheirBounds) {
    class Stripes final : public Integrand {
    public:
        explicit Stripes(RenderSpace s) : space_(std::move(s)) {}
        const RenderSpace& space() const override { return space_; }
        void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
            for (std::size_t i = 0; i < n; ++i) {
                const float v = p[i * space_.D()] < 0.5f ? 1e30f : 1e-30f;
                out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
            }
        }

    private:
        RenderSpace space_;
    };
    for (int D : {2, 7}) {
        const Stripes f(spaceD(D));
        const std::string what = "stripes 1e30/1e-30 D " + std::to_string(D);
        const RenderResult r = renderKdTree(f, settings(13, 8, 16));
        maybePrint(what, r.stats.accuracy);
        expectWithinBounds(r.stats.accuracy, what);
    }
}

// Each parameter at both ends of its range (the one list, kd_parameter_extremes.h).
TEST(AccuracyShadow, ParameterExtremesAreWithinTheirBounds) {
    for (int D : {2, 7}) {
        const LinearIntegrand f(spaceD(D));
        for (const kdar::test::KdParameterExtreme& c : kdar::test::kdParameterExtremes()) {
            const std::string what = std::string(c.name) + " D " + std::to_string(D);
            SamplerSettings s = settings(16, 12, 16);
            c.set(s);
            const RenderResult r = renderKdTree(f, s);
            maybePrint(what, r.stats.accuracy);
            expectWithinBounds(r.stats.accuracy, what);
        }
    }
}

// Deep trees: many samples in few pixels (4096 spp on 4×3), and rows of 4096 and
// 3000 pixels (the widest the extremes tests render; 3000 is not a power of two,
// so x·W rounds): part volumes and covers are at their worst there. Part
// volumes exist with Poisson tries only (one try draws Sobol points over the
// whole stratum), so each case runs with 1 and with 4 tries.
TEST(AccuracyShadow, DeepTreesAndWideImagesAreWithinTheirBounds) {
    for (int D : {2, 7}) {
        const LinearIntegrand f(spaceD(D));
        for (auto [W, H, spp] :
             {std::tuple{4, 3, 4096}, std::tuple{4096, 1, 4}, std::tuple{4096, 1, 64}, std::tuple{3000, 2, 16}})
            for (int tries : {1, 4}) {
                const std::string what = std::to_string(W) + "x" + std::to_string(H) + " spp " + std::to_string(spp) +
                                         " D " + std::to_string(D) + " tries " + std::to_string(tries);
                SamplerSettings s = settings(W, H, spp);
                s.dartTries = tries;
                const RenderResult r = renderKdTree(f, s);
                maybePrint(what, r.stats.accuracy);
                if (tries > 1) expectRows(r.stats.accuracy, {"darts/part volume"}, what);
                expectWithinBounds(r.stats.accuracy, what);
            }
    }
}

namespace {

// A stage-1 wave (one tree over [0,1)^D, no generations) of `count` samples of
// value v, uniform in the cube of side 2^-k at 0.3 (a hash, not the RNG), built
// by the kernels with split threshold `split`: D = 7 and small k give leaves of
// 2^-140 of the space.
struct ClusterWave {
    kd::Wave w;
    ClusterWave(uint32_t D, uint32_t count, int k, uint32_t split, float v) {
        kd::KdParams p{};
        p.ip = kd::uvec4(D, 1u, split, 1u);
        p.iq = kd::uvec4(1u, 0u, D >= 3 ? 2u : KD_NONE, D >= 3 ? KD_FLAG_FMOT : 0u);
        p.ir = kd::uvec4(16u, 12u, KD_KNN_LEAVES, 0u);
        p.fp = kd::vec4(0.6f, 3.0f, 4.0f, 1.0f);
        p.fq = kd::vec4(0.0f, 1.0f, 8.0f, 0.75f);
        for (int d = 0; d < 8; ++d) p.scale[d] = 1.0f;
        p.scale[0] = 16.0f;
        p.scale[1] = 12.0f;
        kd::TreeSpec sp;
        sp.subspace = 0xFFFFFFFFu;
        sp.sampleCap = count + 1;
        sp.nodeCap = kd::nodeCapacity(count + 1, split);
        for (int d = 0; d < 8; ++d) sp.rootHi[d] = sp.coreHi[d] = 1.0f;
        w.allocate(p, {sp});
        kd::Kernels kk = w.kernels();
        const float side = std::ldexp(1.0f, -k);
        for (uint32_t i = 0; i < count; ++i) {
            float pos[8] = {};
            for (uint32_t d = 0; d < D; ++d) pos[d] = 0.3f + side * kd::rngFloat(9u, d, i, 0u);
            const uint32_t s = w.addSample(0, pos, KD_S_OWN | KD_S_EVAL);
            kk.kdWriteValue(s, v, v, v, 2.0f + pos[0], 3.0f * pos[1], 0.5f);
        }
        kd::buildAll(w);
    }
    float minLog2Vol() const {
        float m = 0.0f;
        for (uint32_t n = 0; n < w.field(0, KT_NODE_COUNT); ++n) m = std::min(m, w.nstat[size_t(n) * 4 + 2]);
        return m;
    }
};

AccuracyReport stage1Report(const kd::Wave& w, uint32_t D) {
    sampler::AccuracyShadow shadow(16, 12, D, false);
    shadow.checkSetup();
    shadow.checkStage1(w);
    return shadow.report();
}

}  // namespace

// Leaves of 2^-140 of a D = 7 space (2^15 samples in a cube of side 2^-20, one
// per leaf): the log2 volumes, errors and radii stay within their bounds, and the
// volume's relative error stays below the ceiling although it grows with |log2 vol|.
TEST(AccuracyShadow, TinyLeafVolumesInDeepD7TreesAreWithinTheirBounds) {
    const ClusterWave c(7, 1u << 15, 20, 1, 0.7f);
    EXPECT_LT(c.minLog2Vol(), -130.0f) << "the tree must reach tiny leaves";
    const AccuracyReport r = stage1Report(c.w, 7);
    maybePrint("cluster D 7 2^15 samples side 2^-20", r);
    expectRows(r, {"stage1/log2 volume", "stage1/leaf error", "stage1/radius^2"}, "cluster");
    expectWithinBounds(r, "cluster");
}

// One stage-1 leaf of 2^17 samples (u0 = 2^20): the leaf error sums its values in
// float, so its error grows with N (bounded by (3N + ...)u, docs/limits.md).
TEST(AccuracyShadow, AHugeStage1LeafIsWithinItsBound) {
    const ClusterWave c(2, 1u << 17, 1, 1u << 20, 0.7f);
    ASSERT_EQ(c.w.field(0, KT_NODE_COUNT), 1u);
    const AccuracyReport r = stage1Report(c.w, 2);
    maybePrint("one leaf of 2^17 samples", r);
    EXPECT_EQ(r.overBound(), 0u) << table(r);
    const AccuracyRow* e = r.find("stage1", "leaf error");
    ASSERT_NE(e, nullptr);
    EXPECT_LE(e->maxRel, 0x1p-9) << table(r);
}

namespace {

// The CPU reference with one value changed after a stage: what a wrong kernel
// (or a broken float path) would leave. The shadow must report it.
class TamperingBackend final : public WaveBackend {
public:
    using Tamper = std::function<void(kd::Wave&, const std::string& stage)>;
    TamperingBackend(const Integrand& f, Tamper t) : cpu_(f), tamper_(std::move(t)) {}
    std::string name() const override { return "cpu (tampered)"; }
    std::uint64_t maxBufferBytes() const override { return cpu_.maxBufferBytes(); }
    void build(kd::Wave& w) override { cpu_.build(w); }
    kd::RoundStats rounds(kd::Wave& w) override {
        kd::RoundStats r = cpu_.rounds(w);
        if (waves_ == 0) tamper_(w, "rounds");
        return r;
    }
    void noise(kd::Wave& w) override { cpu_.noise(w); }
    void splat(kd::Wave& w) override {
        cpu_.splat(w);
        if (waves_++ == 0) tamper_(w, "splat");
    }
    bool runsCpuReference() const override { return true; }

private:
    CpuWaveBackend cpu_;
    Tamper tamper_;
    int waves_ = 0;
};

AccuracyReport tamperedReport(const TamperingBackend::Tamper& t) {
    const LinearIntegrand f(spaceD(7));
    TamperingBackend b(f, t);
    return renderKdTree(f, settings(16, 12, 16), b).stats.accuracy;
}

void expectCaught(const AccuracyReport& r, const char* stage, const char* quantity, const std::string& where) {
    const AccuracyRow* row = r.find(stage, quantity);
    ASSERT_NE(row, nullptr) << stage << "/" << quantity;
    EXPECT_GE(row->overBound, 1u) << stage << "/" << quantity << "\n" << table(r);
    EXPECT_GT(row->worstRatio, 1.0);
    EXPECT_NE(row->whereRatio.find(where), std::string::npos) << row->whereRatio << " should name " << where;
}

}  // namespace

// The shadow can fail: one value off by far less than a visible amount, in each
// stage the shadow watches, is reported over its bound and named.
TEST(AccuracyShadow, APerturbedValueIsReportedWhereItIs) {
    // A pixel record's Σ w, 2^-12 too large: the accumulator and the pixel.
    {
        uint32_t px = 0, py = 0;
        const AccuracyReport r = tamperedReport([&](kd::Wave& w, const std::string& stage) {
            if (stage != "splat") return;
            // The record of tree 0 with the largest Σ w (most of its pixel's weight).
            const uint32_t pw = w.field(0, KT_PW), ph = w.field(0, KT_PH), base = w.field(0, KT_IMG_BASE);
            double best = -1.0;
            size_t at = 0;
            for (uint32_t p = 0; p < pw * ph; ++p) {
                const size_t o = (size_t(base) + p) * KD_IMG_WORDS + 2 * KD_ACC_DEN;
                float m;
                std::memcpy(&m, &w.simg[o], 4);
                const double v = std::ldexp(double(m), int32_t(w.simg[o + 1]));
                if (v > best) best = v, at = o, px = w.field(0, KT_PX0) + p % pw, py = w.field(0, KT_PY0) + p / pw;
            }
            float m;
            std::memcpy(&m, &w.simg[at], 4);
            m *= 1.0f + 0x1p-12f;
            std::memcpy(&w.simg[at], &m, 4);
        });
        const std::string at = "pixel (" + std::to_string(px) + ", " + std::to_string(py) + ")";
        expectCaught(r, "splat", "accumulator", at + " w");
        expectCaught(r, "image", "pixel value", at);
    }
    // The weight of the last sample of tree 0 (its last generation), 2^-16 too large.
    {
        uint32_t sample = 0;
        const AccuracyReport r = tamperedReport([&](kd::Wave& w, const std::string& stage) {
            if (stage != "rounds") return;
            sample = w.field(0, KT_SAMPLE_COUNT) - 1;
            w.saux[(size_t(w.field(0, KT_SAMPLE_BASE)) + sample) * 4 + 3] *= 1.0f + 0x1p-16f;
        });
        expectCaught(r, "darts", "weight", "subspace 0 sample " + std::to_string(sample) + " ");
    }
    // A node's log2 volume, 2^-10 off.
    {
        const AccuracyReport r = tamperedReport([&](kd::Wave& w, const std::string& stage) {
            if (stage == "rounds") w.nstat[(size_t(w.field(0, KT_NODE_BASE)) + 1) * 4 + 2] += 0x1p-10f;
        });
        expectCaught(r, "tree", "log2 volume", "subspace 0 node 1");
    }
    // A stage-1 leaf's log2 error, 10^-5 off (a relative 7e-6 of ε).
    {
        ClusterWave c(7, 256, 4, 8, 0.7f);
        uint32_t leaf = 0;
        while (c.w.nlink[leaf * 4] != KD_NONE) ++leaf;
        c.w.nstat[leaf * 4] += 1e-5f;
        expectCaught(stage1Report(c.w, 7), "stage1", "leaf error", "stage-1 node " + std::to_string(leaf));
    }
}

// Only the CPU reference can be watched: another backend is refused.
TEST(AccuracyShadow, AnotherBackendIsRefused) {
    class Elsewhere final : public WaveBackend {
    public:
        explicit Elsewhere(const Integrand& f) : cpu_(f) {}
        std::string name() const override { return "elsewhere"; }
        void build(kd::Wave& w) override { cpu_.build(w); }
        kd::RoundStats rounds(kd::Wave& w) override { return cpu_.rounds(w); }
        void noise(kd::Wave& w) override { cpu_.noise(w); }
        void splat(kd::Wave& w) override { cpu_.splat(w); }

    private:
        CpuWaveBackend cpu_;
    };
    const LinearIntegrand f(spaceD(2));
    Elsewhere b(f);
    try {
        renderKdTree(f, settings(8, 8, 4), b);
        ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("CPU reference"), std::string::npos) << e.what();
    }
}

namespace {

const char* kScene = R"(LookAt 0 1 -5  0 0.5 0  0 1 0
Camera "perspective" "float fov" [40] "float lensradius" [0.05] "float focaldistance" [5]
Film "rgb" "integer xresolution" [12] "integer yresolution" [8] "string filename" ["s.exr"]
Sampler "independent" "integer pixelsamples" [4]
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4]
  Translate 0 3 0
  Shape "sphere" "float radius" [0.5]
AttributeEnd
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] "integer indices" [0 1 2 0 2 3]
AttributeBegin
  ActiveTransform StartTime
  Translate 0 0.5 0
  ActiveTransform EndTime
  Translate 0.5 0.5 0
  ActiveTransform All
  Shape "sphere" "float radius" [0.5]
AttributeEnd
)";

}  // namespace

// kdar render --accuracy-shadow prints the table and adds it to --stats.
TEST(AccuracyShadowCli, RenderPrintsTheTableAndAddsItToTheStats) {
    kdar::test::TempDir dir("kdar-shadow");
    std::ofstream(dir.file("s.pbrt")) << kScene;
    const auto r = kdar::test::runKdar("render " + dir.file("s.pbrt") + " --device cpu --accuracy-shadow -o " +
                                       dir.file("s.exr") + " --stats " + dir.file("s.json"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("accuracy shadow"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("pixel value"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("over their float-error bound"), std::string::npos) << r.output;
    const nlohmann::json j = nlohmann::json::parse(kdar::test::readBytes(dir.file("s.json")));
    ASSERT_TRUE(j.contains("accuracy_shadow")) << j.dump(2);
    ASSERT_GT(j["accuracy_shadow"].size(), 10u);
    for (const auto& row : j["accuracy_shadow"]) {
        EXPECT_EQ(row["over_bound"], 0) << row.dump();
        EXPECT_TRUE(row.contains("max_rel") && row.contains("where") && row.contains("bound")) << row.dump();
    }
    EXPECT_EQ(j["figures"]["accuracy_over_bound"], 0);
    // Without the flag: no table, no JSON field.
    const auto plain = kdar::test::runKdar("render " + dir.file("s.pbrt") + " --device cpu -o " + dir.file("t.exr") +
                                           " --stats " + dir.file("t.json"));
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_EQ(plain.output.find("accuracy shadow"), std::string::npos);
    EXPECT_FALSE(nlohmann::json::parse(kdar::test::readBytes(dir.file("t.json"))).contains("accuracy_shadow"));
}

// With --validate too: the darts the shadow keeps are records outside the tree
// (KD_FLAG_DIRECT_KEEP), which the tree invariants allow (the validator once
// refused them: "root counts 515 samples, tree has 46435").
TEST(AccuracyShadowCli, WithTheTreeValidatorToo) {
    kdar::test::TempDir dir("kdar-shadow-validate");
    std::ofstream(dir.file("s.pbrt")) << kScene;
    const auto r = kdar::test::runKdar("render " + dir.file("s.pbrt") + " --device cpu --accuracy-shadow --validate -o " +
                                       dir.file("s.exr"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("pixel value"), std::string::npos) << r.output;
}

// On a Vulkan device, or with a sampler that has no kd-tree kernels, it is refused
// before sampling, and nothing is written.
TEST(AccuracyShadowCli, RefusedOnVulkanDevicesAndOtherSamplers) {
    kdar::test::TempDir dir("kdar-shadow");
    std::ofstream(dir.file("s.pbrt")) << kScene;
    for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
             {"--device lavapipe", "--accuracy-shadow runs on the CPU reference only"},
             {"--device gpu", "--accuracy-shadow runs on the CPU reference only"},
             {"--sampler random", "--sampler random has none"}}) {
        const auto r = kdar::test::runKdar("render " + dir.file("s.pbrt") + " --accuracy-shadow " + args + " -o " +
                                           dir.file("x.exr"));
        EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(says), std::string::npos) << args << "\n" << r.output;
        EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr"))) << args;
    }
}
