// convergence.h — a sampler's error against the exact truth of an analytic
// case, over several seeds, with bias and variance apart.
//
// The measurement behind the statistical tests (tests/sampler_truth_test.cpp)
// and bench/analytic_bench.cpp. All figures use the RGB values of the image and
// the exact pixel means (kdar/analytic.h); relative figures divide by
// truth² + 0.01 per value, as `kdar compare`'s relMSE does.
#pragma once

#include <functional>
#include <string>

#include "kdar/analytic.h"
#include "kdar/sampler.h"

namespace kdar::analytic {

using SamplerFn = std::function<RenderResult(const Integrand&, const SamplerSettings&)>;

struct Convergence {
    std::string caseName, sampler;
    int spp = 0, seeds = 0;
    double seconds = 0.0;       // mean wall time of one render
    double relMSE = 0.0;        // mean over seeds of mean (img − T)² / (T² + 0.01)
    double mse = 0.0;           // mean over seeds of mean (img − T)²
    double bias2 = 0.0;         // relMSE units: mean of ((m̄ − T)² − s²/n) / (T² + 0.01), m̄, s² over seeds
    double variance = 0.0;      // relMSE units: mean of s² / (T² + 0.01)
    double meanTruth = 0.0;     // mean of all RGB values of the truth
    double meanImage = 0.0;     // the same of the images, averaged over seeds
    double meanSE = 0.0;        // standard error of meanImage over seeds
    double bandTruth = 0.0;     // the same over the edge band: pixels whose truth differs by
    double bandImage = 0.0;     // more than 1 % from an 8-neighbour's
    double bandSE = 0.0;
    int bandPixels = 0;
    long zeroLeaks = 0;         // pixels (× seeds) whose truth is exactly 0 and image is not
    long lostPositives = 0;     // pixels (× seeds) where a reconstructed sample of positive value
                                // landed and whose image is exactly 0 (the kd-tree's stage-1
                                // samples steer, they are not reconstructed: not counted)
    double worstBandError = 0.0;  // max over band pixels of |m̄ − T| / (SE + 1e-3·(|T| + 1e-30)):
                                  // the largest per-pixel z-like bias (diagnostic)

    double meanZ() const;  // (meanImage − meanTruth) / meanSE (0 when both agree exactly)
    double bandZ() const;
    double energyError() const;  // (meanImage − meanTruth) / meanTruth
};

// Renders `c` with `sampler` at `spp` for seeds base.seed .. base.seed + seeds − 1
// (resolution from the case).
Convergence measure(const AnalyticIntegrand& c, const std::string& samplerName, const SamplerFn& sampler,
                    SamplerSettings base, int spp, int seeds);

// One row of the table bench/ prints (a header with columns when row == nullptr).
std::string formatRow(const Convergence* row);

}  // namespace kdar::analytic
