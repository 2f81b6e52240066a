// accuracy_shadow.h — the accuracy shadow (SamplerSettings::accuracyShadow;
// kdar/accuracy.h; docs/limits.md, "Float error, measured by the accuracy
// shadow"): an oracle that watches the kd-tree sampler's CPU reference and, for
// each stage of each wave, recomputes the stage's key quantities in double
// (accuracy_oracle.h) from the float inputs that stage had, so that each stage's
// own rounding is measured and errors do not compound across stages.
//
//   stage   quantity            compared                                        when
//   setup   gamma, pi^(D/2),    kdGammaHalfPlus1, kdPiHalfPow, kdLog2UnitBall   once
//           unit ball
//   stage1  log2 volume         nstat.z of every node                           after stage 1
//           leaf error, f~      nstat.x, nstat.y of every leaf (all visible)
//           radius^2            r² of a stage-1 dart in each leaf (UΩ, Eq. 2–4)
//   border  radius              the border extension of each subspace           before stage 2
//   plan    leaf error, f~      every leaf, the values a generation's plan saw  each generation pass
//           core log2 volume    each stratum ∩ core
//           radius^2            r² of the stratum's darts (its planned count)
//   darts   weight              each stage-2 sample's c_g·vol(stratum)/n        each finished generation
//           part volume         the volume of the part it was drawn in vs vol/n
//   tree    log2 volume         nstat.z of every node of every wave's trees     after the rounds
//   splat   cell cover          each leaf's cell ∩ pixel slab (kdOverlap1·kdVolOther)  after the splat
//           fallback weight     cover / survivors
//           accumulator         each pixel record (m·2^e) vs the exact sum of its float terms
//   image   pixel value         the image vs Σ v·w / Σ w of every term of every wave, exactly
//           weight sum          the weight AOV vs the exact Σ of the covers
//
// Only reads the buffers: the render is bit-identical with the shadow on or off.
// Thread-safe: the generation-pass hooks run on worker threads; each call tallies
// locally and merges under a lock; ties between equal errors go to the smaller
// location, so the report does not depend on the thread count.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/accuracy.h"
#include "kdar/image.h"

namespace kdar::sampler {

class AccuracyShadow final : public kd::WaveObserver {
public:
    enum Row {
        SetupGamma, SetupPiPow, SetupUnitBall,
        Stage1Volume, Stage1LeafError, Stage1Ft, Stage1Radius,
        BorderRadius,
        PlanLeafError, PlanFt, PlanCoreVolume, PlanRadius,
        DartWeight, DartPartVolume,
        TreeVolume,
        SplatCover, SplatFallback, SplatAccumulator,
        ImagePixel, ImageWeight,
        RowCount
    };
    // Where an item is: kind and up to five numbers (compared in this order for ties).
    struct Where {
        enum Kind : uint32_t { None, Dim, Stage1Node, Subspace, Node, Sample, Cell, Record, Pixel } kind = None;
        std::array<uint32_t, 5> v{};
        bool operator<(const Where& o) const { return kind != o.kind ? kind < o.kind : v < o.v; }
    };
    struct Tally {
        uint64_t count = 0, nearZero = 0, over = 0, skipped = 0;
        double maxRel = -1.0, maxAbs = -1.0, worst = -1.0;
        Where relAt, absAt, worstAt;
        // One item: float value f, double value d, its bound (u), and below which
        // |d| it is compared absolutely. scale: what the error is relative to
        // (|d| when 0; Σ|terms| for sums).
        void add(double f, double d, double boundU, double tiny, const Where& at, double scale = 0.0);
        void merge(const Tally& o);
    };
    using Tallies = std::array<Tally, RowCount>;

    // W, H: the image; D; cells: the cells estimator (its Σ v·w and Σ w terms are not enumerated).
    AccuracyShadow(int W, int H, uint32_t D, bool cells);

    void checkSetup();
    void checkStage1(const kd::Wave& w);
    void checkBorderRadius(uint32_t subspace, float log2vol, float n, float rho, float ext);
    void beginWave(uint32_t wave, const kd::Wave& w);  // names the wave's trees by subspace
    void checkTreeVolumes(const kd::Wave& w);
    void checkFinishedGenerations(const kd::Wave& w);  // the last generation of every tree (after rounds)
    void checkSplat(const kd::Wave& w);
    void checkImage(const Image& img);

    void beforeGenerationPass(const kd::Wave& w, uint32_t t) override;
    void afterGenerationPass(const kd::Wave& w, uint32_t t) override;

    AccuracyReport report() const;
    static const char* stageOf(Row r);
    static const char* quantityOf(Row r);
    static const char* boundOf(Row r);

private:
    void merge(const Tallies& local);
    void checkGeneration(const kd::Wave& w, uint32_t t, Tallies& out) const;
    void checkPlan(const kd::Wave& w, uint32_t t, Tallies& out) const;
    void checkLeafErrors(const kd::Wave& w, uint32_t t, uint32_t vis, Row errRow, Row ftRow, Where::Kind kind,
                         Tallies& out) const;
    void checkVolumes(const kd::Wave& w, Row row, Where::Kind kind, Tallies& out) const;
    std::string describe(Row r, const Where& at) const;

    int W_, H_;
    uint32_t D_;
    bool cells_;
    uint32_t wave_ = 0;
    std::vector<uint32_t> subspaceOf_;  // tree → subspace id, for the current wave
    mutable std::mutex mutex_;
    Tallies tallies_{};
    // Per pixel and accumulator (splat.h KD_ACC_*): the exact sum of every term of
    // every wave (double with compensation: products of two floats are exact in
    // double), Σ|terms| and the number of terms.
    std::vector<double> sum_, comp_, abs_;
    std::vector<uint32_t> terms_;
    std::vector<double> floatDen_;  // Σ w of the float records (the host's branch: a sample landed in the pixel)
};

}  // namespace kdar::sampler
