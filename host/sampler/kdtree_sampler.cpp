// kdtree_sampler.cpp — renderKdTree: the kd-tree parallel adaptive sampler of
// Liu, Wu & Zheng 2012 (paper §4–§6; DESIGN.md §3), on one worker or spread
// over several (subspace_exchange.h).
//
// The plan (kd_plan.h: stage 1 → subspaces and budgets → tree specs); stage 2
// in waves sized from memBytes (kd_waves.h: gather stage-1 samples of the
// extended boxes, build, rounds of K darts per subspace, noise removal, final
// split + splat into sub-images); the fold of the sub-images into double
// accumulators in subspace order (kd_image.h). Every subspace's work depends
// only on its own inputs and the fold order is the subspace order, so the
// image is bitwise the same for any thread count, wave size and worker count.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>

#include <optional>

#include "cpu_reference/parallel.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "kdar/subspace_exchange.h"
#include "kdar/wave_backend.h"
#include "sampler/accuracy_shadow.h"
#include "sampler/balance.h"
#include "sampler/fnv.h"
#include "sampler/kd_image.h"
#include "sampler/kd_plan.h"
#include "sampler/kd_waves.h"

namespace kdar {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// FNV-1a over what every worker of a distributed render must agree on: the
// image size and sample count, and stage 1's samples (positions and values:
// two tracers that disagree give different values).
uint64_t stage1Fingerprint(const sampler::KdPlan& plan, const SamplerSettings& s) {
    uint64_t h = sampler::kFnvBasis;
    for (int v : {s.width, s.height, s.spp, plan.cfg.D}) h = sampler::fnvWord(h, uint32_t(v));
    h = sampler::fnvWord(h, uint32_t(plan.subspaces.size()));
    for (float f : plan.s1.wave.spos) h = sampler::fnvWord(h, sampler::floatBits(f));
    for (float f : plan.s1.wave.sval) h = sampler::fnvWord(h, sampler::floatBits(f));
    return h;
}

}  // namespace

// The CPU path's progress: the fraction of NT evaluated so far, reported from the
// evaluating worker (the callback is thread-safe and monotone per call site by
// contract; the count is atomic, so each report is at least the previous one).
class ProgressIntegrand final : public Integrand {
public:
    ProgressIntegrand(const Integrand& f, const SamplerSettings& s)
        : f_(f), report_(s.progress), total_(double(s.width) * double(s.height) * double(s.spp)) {}
    const RenderSpace& space() const override { return f_.space(); }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        f_.evaluate(p, n, out);
        count(n);
    }
    void evaluateRadiance(const float* p, std::size_t n, SampleValue* out) const override {
        f_.evaluateRadiance(p, n, out);
        count(n);
    }

private:
    void count(std::size_t n) const {
        const uint64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
        if (done - std::min(done, reported_.load(std::memory_order_relaxed)) >= uint64_t(total_ / 200.0) + 1) {
            reported_.store(done, std::memory_order_relaxed);
            report_(std::min(1.0, double(done) / total_));
        }
    }

    const Integrand& f_;
    const std::function<void(double)>& report_;
    double total_;
    mutable std::atomic<uint64_t> done_{0}, reported_{0};
};

RenderResult renderKdTree(const Integrand& f, const SamplerSettings& s) {
    if (!s.progress) {
        CpuWaveBackend cpu(f);
        return renderKdTree(f, s, cpu);
    }
    ProgressIntegrand counted(f, s);
    CpuWaveBackend cpu(counted);
    return renderKdTree(counted, s, cpu);
}

namespace {

RenderResult renderKdTreeOn(const Integrand& f, const SamplerSettings& s, WaveBackend& backend,
                            SubspaceExchange* exchange) {
    const bool distributed = exchange && exchange->workers() > 1;
    if (s.waveSubspaces < 0) throw Error("kd-tree sampler: waveSubspaces must be >= 0");
    if (s.accuracyShadow && !backend.runsCpuReference())
        throw Error("kd-tree sampler: the accuracy shadow watches the CPU reference's loops; backend " +
                    backend.name() + " runs them elsewhere (render on the CPU: --device cpu)");
    if (s.accuracyShadow && distributed)
        throw Error("kd-tree sampler: the accuracy shadow watches one process's loops; run it without mpirun");
    WorkerLimit limit(s.threads);
    backend.setSyncEveryStage(s.validate);  // the validator reads the host copy
    // The accuracy shadow (accuracy_shadow.h): reads the buffers after each stage
    // and around each generation pass; changes nothing.
    std::unique_ptr<sampler::AccuracyShadow> shadow;
    if (s.accuracyShadow) {
        shadow = std::make_unique<sampler::AccuracyShadow>(s.width, s.height, uint32_t(f.space().D()),
                                                           s.reconstruction == Reconstruction::Cells);
        shadow->checkSetup();
    }

    const sampler::KdPlan plan = sampler::planKdRender(f, s, backend, shadow.get());
    const size_t nsub = plan.subspaces.size();
    std::vector<std::vector<uint32_t>> shares(1);
    for (uint32_t i = 0; i < nsub; ++i) shares[0].push_back(i);
    // A subspace's work grows with the samples its tree holds: its stage-1
    // samples and its budget.
    std::vector<double> cost(nsub);
    for (size_t i = 0; i < nsub; ++i)
        cost[i] = double(plan.subspaces[i].initial.size()) + double(plan.subspaces[i].spec.budget);
    if (distributed) {
        shares = sampler::balanceSubspaces(cost, exchange->workers());
        exchange->ready(shares, stage1Fingerprint(plan, s));
    }
    const int self = distributed ? exchange->self() : 0;
    const std::vector<uint32_t>& mine = shares[size_t(self)];

    std::optional<sampler::SubspaceAssembler> assembler;
    if (self == 0) assembler.emplace(s.width, s.height, nsub);
    std::vector<sampler::SubspaceImage> outgoing;
    const auto emit = [&](sampler::SubspaceImage&& im) {
        if (assembler) assembler->add(std::move(im), plan);
        else outgoing.push_back(std::move(im));
    };
    const auto progress = [&](size_t done, size_t total) {  // a device path reports per wave
        if (s.progress) s.progress(double(done) / double(std::max<size_t>(total, 1)));
    };
    sampler::WaveTotals tot = sampler::runKdWaves(plan, s, mine, backend, shadow.get(), emit, progress);
    const double ownSeconds = tot.stage2Seconds + tot.reconstructSeconds + tot.splatSeconds;

    RenderResult result;
    if (self != 0) {
        // A worker's result: no image, its own figures (the CLI writes nothing).
        exchange->send(sampler::packShare(tot, outgoing));
        result.stats.set("worker", self);
        result.stats.peakBytes = tot.peakBytes;
        return result;
    }
    std::vector<double> workerSeconds(distributed ? size_t(exchange->workers()) : 1, 0.0);
    workerSeconds[0] = ownSeconds;
    size_t workerPeakMax = tot.peakBytes;
    double gatherSeconds = 0.0, waitSeconds = 0.0;
    if (distributed) {
        auto tg = Clock::now();
        exchange->receive([&](int w, std::vector<uint8_t>&& bytes) {
            auto tf = Clock::now();
            sampler::WaveTotals t;
            std::vector<sampler::SubspaceImage> images;
            sampler::unpackShare(bytes, exchange->workerName(w), t, images);
            bytes = {};
            for (sampler::SubspaceImage& im : images) assembler->add(std::move(im), plan);
            tot.rounds += t.rounds;
            tot.darts += t.darts;
            tot.stalled += t.stalled;
            tot.waves += t.waves;
            workerPeakMax = std::max(workerPeakMax, t.peakBytes);
            workerSeconds[size_t(w)] = t.stage2Seconds + t.reconstructSeconds + t.splatSeconds;
            gatherSeconds += since(tf);
        });
        // Waiting for the last share is the other workers' longer stage 2 (load
        // imbalance), not the cost of the gather itself (unpack and fold).
        waitSeconds = std::max(0.0, since(tg) - gatherSeconds);
        // The root held the early sub-images beside its own waves.
        tot.peakBytes += assembler->peakHeldBytes();
    }
    auto t5 = Clock::now();
    result = assembler->finish(plan, tot);
    RenderStats& st = result.stats;
    st.addStage("stage1", plan.stage1Seconds);
    st.addStage("stage2", plan.planSeconds + tot.stage2Seconds);
    st.addStage("reconstruct", tot.reconstructSeconds);
    if (distributed) {
        st.addStage("wait", waitSeconds);
        st.addStage("gather", gatherSeconds);
    }
    st.addStage("splat", tot.splatSeconds + since(t5));
    if (distributed) {
        st.set("workers", exchange->workers());
        st.set("load_imbalance", sampler::loadImbalance(workerSeconds));
        for (size_t w = 0; w < workerSeconds.size(); ++w)
            st.set("worker" + std::to_string(w) + "_stage2_seconds", workerSeconds[w]);
        std::vector<double> shareCost(workerSeconds.size(), 0.0);
        for (size_t w = 0; w < shares.size(); ++w)
            for (uint32_t id : shares[w]) shareCost[w] += cost[id];
        st.set("planned_imbalance", sampler::loadImbalance(shareCost));
        st.set("bytes_gathered", double(exchange->bytesReceived()));
        st.set("worker_peak_bytes_max", double(workerPeakMax));
    }
    // What this plan would give on more workers, by the balancer's cost model
    // (docs/scale-out.md extrapolates from these).
    for (int w : {8, 64}) {
        std::vector<double> loads;
        for (const auto& share : sampler::balanceSubspaces(cost, w)) {
            loads.push_back(0.0);
            for (uint32_t id : share) loads.back() += cost[id];
        }
        st.set("planned_imbalance_" + std::to_string(w), sampler::loadImbalance(loads));
    }
    if (shadow) {
        shadow->checkImage(result.image);
        st.accuracy = shadow->report();
        st.set("accuracy_over_bound", double(st.accuracy.overBound()));
    }
    return result;
}

}  // namespace

RenderResult renderKdTree(const Integrand& f, const SamplerSettings& s, WaveBackend& backend) {
    return renderKdTreeOn(f, s, backend, nullptr);
}

RenderResult renderKdTree(const Integrand& f, const SamplerSettings& s, WaveBackend& backend,
                          SubspaceExchange& exchange) {
    return renderKdTreeOn(f, s, backend, &exchange);
}

}  // namespace kdar
