// scaleout_test.cpp — a kd-tree render spread over workers gives the bits of
// one process (docs/scale-out.md): the balancer, the share format, the fold in
// subspace order whatever the arrival order, and failures that end every
// worker instead of hanging one. Workers are threads here (ThreadExchangeHub);
// the same render under mpirun is tests/mpi_render_test.cpp (label mpi).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <mutex>
#include <numeric>
#include <random>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "kdar/wave_backend.h"
#include "sampler/balance.h"
#include "sampler/kd_image.h"
#include "sampler/kd_plan.h"
#include "sampler/subspace_image.h"
#include "scaleout/thread_exchange.h"

using namespace kdar;

namespace {

// A moving edge over a smooth ramp in x y t: subspaces of very different cost.
class EdgeIntegrand : public Integrand {
public:
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) {
            const float* q = p + i * 3;
            const float v = 0.25f + 0.5f * q[1] + (q[0] > 0.3f + 0.4f * q[2] ? 0.75f : 0.0f);
            out[i] = SampleValue{};
            out[i].rgb[0] = v;
            out[i].rgb[1] = 0.5f * v;
            out[i].rgb[2] = 1.0f - q[1];
            out[i].depth = 1.0f;
        }
    }

private:
    RenderSpace space_ = makeRenderSpace(true, false, false);
};

SamplerSettings settings() {
    SamplerSettings s;
    s.width = 40;
    s.height = 32;
    s.spp = 6;
    s.seed = 5;
    s.u0 = 8;
    return s;
}

RenderResult renderOnWorkers(const Integrand& f, const SamplerSettings& s, int workers,
                             std::vector<RenderResult>* all = nullptr) {
    std::vector<RenderResult> results(static_cast<size_t>(workers));
    scaleout::ThreadExchangeHub::run(workers, [&](int w, SubspaceExchange& ex) {
        CpuWaveBackend cpu(f);
        results[size_t(w)] = renderKdTree(f, s, cpu, ex);
    });
    if (all) *all = results;
    return results[0];
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(Balance, LongestFirstOntoTheLeastLoaded) {
    // 3→0, 3→1, 2→0, 2→1, 2→0: loads 7 and 5 (the best is 6 and 6; LPT is within 4/3).
    const auto shares = sampler::balanceSubspaces({3, 3, 2, 2, 2}, 2);
    ASSERT_EQ(shares.size(), 2u);
    EXPECT_EQ(shares[0], (std::vector<uint32_t>{0, 2, 4}));
    EXPECT_EQ(shares[1], (std::vector<uint32_t>{1, 3}));
    EXPECT_DOUBLE_EQ(sampler::loadImbalance({7, 5}), 7.0 / 6.0);
}

TEST(Balance, EveryIdOnceAndTheListSchedulingBound) {
    std::mt19937 rng(3);
    std::lognormal_distribution<double> cost(0.0, 1.5);
    for (int workers : {1, 2, 3, 7, 64}) {
        std::vector<double> c(500);
        for (double& v : c) v = cost(rng);
        const auto shares = sampler::balanceSubspaces(c, workers);
        std::vector<int> seen(c.size(), 0);
        double makespan = 0.0;
        for (const auto& s : shares) {
            EXPECT_TRUE(std::is_sorted(s.begin(), s.end()));
            double load = 0.0;
            for (uint32_t id : s) seen[id]++, load += c[id];
            makespan = std::max(makespan, load);
        }
        EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int n) { return n == 1; }));
        // Any greedy list schedule ends by mean load + largest job.
        const double mean = std::accumulate(c.begin(), c.end(), 0.0) / workers;
        EXPECT_LE(makespan, mean + *std::max_element(c.begin(), c.end()) + 1e-9) << workers;
        EXPECT_EQ(shares, sampler::balanceSubspaces(c, workers)) << "deterministic";
    }
}

TEST(Balance, AFasterWorkerTakesMore) {
    // Worker 1 needs half the seconds per unit of cost: it gets two thirds.
    const auto shares = sampler::balanceSubspaces(std::vector<double>(30, 1.0), 2, {1.0, 0.5});
    EXPECT_EQ(shares[0].size(), 10u);
    EXPECT_EQ(shares[1].size(), 20u);
}

TEST(SubspaceShare, RoundTripsAndRefusesDamage) {
    sampler::WaveTotals t;
    t.rounds = 7;
    t.darts = 1234567890123ull;
    t.peakBytes = 99;
    t.stage2Seconds = 0.25;
    std::vector<sampler::SubspaceImage> images(3);
    std::mt19937 rng(1);
    for (uint32_t i = 0; i < images.size(); ++i) {
        sampler::SubspaceImage& im = images[i];
        im.subspace = 10 + i;
        im.px0 = i;
        im.pw = 2 + i;
        im.ph = 3;
        im.records.resize(size_t(im.pw) * im.ph * KD_IMG_WORDS);
        im.spp.resize(size_t(im.pw) * im.ph);
        for (uint32_t& v : im.records) v = rng();
        for (uint32_t& v : im.spp) v = rng() % 100;
        im.hash = (uint64_t(rng()) << 32) | rng();
        im.own = i;
    }
    const std::vector<uint8_t> bytes = sampler::packShare(t, images);
    sampler::WaveTotals t2;
    std::vector<sampler::SubspaceImage> back;
    sampler::unpackShare(bytes, "rank 3", t2, back);
    EXPECT_EQ(t2.darts, t.darts);
    EXPECT_EQ(t2.peakBytes, t.peakBytes);
    EXPECT_EQ(t2.stage2Seconds, t.stage2Seconds);
    ASSERT_EQ(back.size(), images.size());
    for (size_t i = 0; i < back.size(); ++i) {
        EXPECT_EQ(back[i].subspace, images[i].subspace);
        EXPECT_EQ(back[i].records, images[i].records);
        EXPECT_EQ(back[i].spp, images[i].spp);
        EXPECT_EQ(back[i].hash, images[i].hash);
    }
    // Every truncation, one extra byte and a foreign magic are refused, naming the sender.
    for (size_t n = 0; n < bytes.size(); n += 7) {
        std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
        back.clear();
        try {
            sampler::unpackShare(cut, "rank 3", t2, back);
            FAIL() << "a share cut at " << n << " bytes was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("from rank 3 is malformed"), std::string::npos) << e.what();
        }
    }
    std::vector<uint8_t> longer = bytes;
    longer.push_back(0);
    back.clear();
    EXPECT_THROW(sampler::unpackShare(longer, "rank 3", t2, back), Error);
    std::vector<uint8_t> foreign = bytes;
    foreign[0] ^= 1;
    back.clear();
    EXPECT_THROW(sampler::unpackShare(foreign, "rank 3", t2, back), Error);
}

TEST(ScaleOut, AnyWorkerCountGivesTheBitsOfOneProcess) {
    EdgeIntegrand f;
    const SamplerSettings s = settings();
    const RenderResult one = renderKdTree(f, s);
    ASSERT_GE(one.stats.get("NDelta"), 8.0) << "a render with few subspaces would test little";
    for (int workers : {2, 3, 4, 7}) {
        std::vector<RenderResult> all;
        const RenderResult r = renderOnWorkers(f, s, workers, &all);
        EXPECT_TRUE(sameBits(one.image.rgb, r.image.rgb)) << workers << " workers";
        for (const char* aov : {"spp", "weight", "error", "subspace"})
            EXPECT_TRUE(sameBits(one.image.aovs.at(aov), r.image.aovs.at(aov))) << aov << ", " << workers;
        for (const char* fig : {"sample_hash", "position_hash", "samples", "NT", "rejected", "generations"})
            EXPECT_EQ(one.stats.get(fig), r.stats.get(fig)) << fig << ", " << workers << " workers";
        EXPECT_EQ(r.stats.get("workers"), double(workers));
        EXPECT_GT(r.stats.get("bytes_gathered"), 0.0);
        EXPECT_GE(r.stats.get("load_imbalance"), 1.0);
        // Every other worker ran a share and returned no image.
        for (int w = 1; w < workers; ++w) {
            EXPECT_EQ(all[size_t(w)].stats.get("worker"), double(w));
            EXPECT_TRUE(all[size_t(w)].image.rgb.empty());
            EXPECT_GT(r.stats.get("worker" + std::to_string(w) + "_stage2_seconds"), 0.0);
        }
    }
}

TEST(ScaleOut, WavesAndWorkersTogether) {
    EdgeIntegrand f;
    SamplerSettings s = settings();
    const RenderResult one = renderKdTree(f, s);
    s.waveSubspaces = 2;  // several waves on every worker
    const RenderResult r = renderOnWorkers(f, s, 3);
    EXPECT_GT(r.stats.get("waves"), 3.0);
    EXPECT_TRUE(sameBits(one.image.rgb, r.image.rgb));
}

namespace {
// The CPU backend, failing in its rounds on request: a device lost mid-render.
class FailingBackend final : public WaveBackend {
public:
    explicit FailingBackend(const Integrand& f) : cpu_(f) {}
    std::string name() const override { return "failing"; }
    void build(kd::Wave& w) override { cpu_.build(w); }
    kd::RoundStats rounds(kd::Wave&) override { throw Error("device failing: lost"); }
    void noise(kd::Wave& w) override { cpu_.noise(w); }
    void splat(kd::Wave& w) override { cpu_.splat(w); }

private:
    CpuWaveBackend cpu_;
};
}  // namespace

TEST(ScaleOut, AFailureEndsEveryWorkerWithItsMessage) {
    EdgeIntegrand f;
    const SamplerSettings s = settings();
    for (int failing : {0, 1, 2}) {
        // Before the plan: worker `failing` throws at once; the others would wait in ready().
        try {
            scaleout::ThreadExchangeHub::run(3, [&](int w, SubspaceExchange& ex) {
                if (w == failing) throw Error("no scene on worker " + std::to_string(w));
                CpuWaveBackend cpu(f);
                (void)renderKdTree(f, s, cpu, ex);
            });
            FAIL() << "a failed worker went unnoticed";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), "no scene on worker " + std::to_string(failing));
        }
        // During stage 2: the worker's backend fails; worker 0 would wait in receive().
        try {
            scaleout::ThreadExchangeHub::run(3, [&](int w, SubspaceExchange& ex) {
                FailingBackend bad(f);
                CpuWaveBackend cpu(f);
                (void)renderKdTree(f, s, w == failing ? static_cast<WaveBackend&>(bad) : cpu, ex);
            });
            FAIL() << "a failed device went unnoticed";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), "device failing: lost");
        }
    }
}

TEST(ScaleOut, TheFoldRefusesForeignAndRepeatedSubImages) {
    EdgeIntegrand f;
    const SamplerSettings s = settings();
    CpuWaveBackend cpu(f);
    const sampler::KdPlan plan = sampler::planKdRender(f, s, cpu, nullptr);
    sampler::SubspaceAssembler fold(s.width, s.height, plan.subspaces.size());
    const kd::TreeSpec& sp = plan.subspaces[1].spec;
    sampler::SubspaceImage im;
    im.subspace = 1;
    im.px0 = sp.px0, im.py0 = sp.py0, im.pw = sp.pw, im.ph = sp.ph;
    im.records.assign(size_t(im.pw) * im.ph * KD_IMG_WORDS, 0u);
    im.spp.assign(size_t(im.pw) * im.ph, 0u);
    sampler::SubspaceImage twice = im, shifted = im, beyond = im;
    fold.add(std::move(im), plan);
    EXPECT_EQ(fold.folded(), 0u) << "subspace 1 waits for subspace 0";
    EXPECT_GT(fold.heldBytes(), 0u);
    EXPECT_THROW(fold.add(std::move(twice), plan), Error);
    const kd::TreeSpec& sp2 = plan.subspaces[2].spec;
    shifted.subspace = 2;
    shifted.px0 = sp2.px0, shifted.py0 = sp2.py0, shifted.pw = sp2.pw + 1, shifted.ph = sp2.ph;
    shifted.records.assign(size_t(shifted.pw) * shifted.ph * KD_IMG_WORDS, 0u);
    shifted.spp.assign(size_t(shifted.pw) * shifted.ph, 0u);
    EXPECT_THROW(fold.add(std::move(shifted), plan), Error);  // not subspace 2's rectangle
    beyond.subspace = uint32_t(plan.subspaces.size());
    EXPECT_THROW(fold.add(std::move(beyond), plan), Error);
    EXPECT_FALSE(fold.complete());
}
