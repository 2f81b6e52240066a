// pixel_sampler.h — the driver shared by the non-adaptive samplers (random,
// sobol, stratified) and the image-plane adaptive one (mitchell): samples per
// pixel, each pixel the box-filtered mean of its finite samples. A sampler
// supplies where sample j of a pixel lies (and, if adaptive, how many each
// pixel takes); the batching, evaluation, reduction, non-finite handling and
// stats are here once, so the baselines differ in their points and nothing else.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "kdar/sampler.h"

namespace kdar {

// Sample positions of one sampler. point() writes the D coordinates of sample
// j of pixel `pixel` (= y·W + x), each in [0, 1); the x and y entries are
// offsets inside the pixel, which the driver maps into the image. It must be a
// pure function of its arguments (it is called from any worker, in any order).
class PixelPoints {
public:
    virtual ~PixelPoints() = default;
    virtual void point(uint32_t pixel, uint32_t j, float* p) const = 0;
};

// Per-pixel sums in sample order (double: 2^24 samples of 1 would stall a
// float), and the luminance moments about each pixel's first finite sample
// (the shift keeps Σ(Y−K)² − (Σ(Y−K))²/n free of cancellation).
struct PixelSums {
    PixelSums(int width, int height);
    int width, height;
    std::vector<double> rgb;     // 3 per pixel
    std::vector<uint32_t> kept;  // finite samples per pixel
    std::vector<double> shift, sumY, sumY2;
    uint64_t evaluated = 0;      // samples evaluated, finite or not
    std::size_t batch = 0;       // the largest evaluation batch of a pass (for the memory stat)
    uint64_t nonFinite = 0;
    uint64_t firstNonFinite = UINT64_MAX;  // pixel · 2^32 + j of the first, in (pixel, j) order
};

// Which samples of a pixel to take: j = first(pixel) .. first(pixel) + count(pixel) − 1.
struct SampleRange {
    std::function<uint32_t(uint32_t pixel)> first, count;
};

// Evaluates every pixel's samples in `range` at `where` and adds them to
// `sums` (one worker per row, pixels in order, samples in j order: the sums
// do not depend on scheduling). Progress goes from progressFrom to progressTo.
void accumulatePixels(const Integrand& f, const SamplerSettings& s, const PixelPoints& where,
                      const SampleRange& range, PixelSums& sums, double progressFrom = 0.0, double progressTo = 1.0);

// The image (mean of the finite samples, 0 without any), AOVs "spp", "weight"
// and "variance" (s²/n of the luminance as for independent samples; 0 below
// two samples), and the stats every pixel sampler reports.
RenderResult finishPixels(const Integrand& f, const PixelSums& sums, double seconds);

// Renders f with spp samples per pixel at `where`. `name` is the sampler's CLI
// name, used in messages.
RenderResult renderPixelSampler(const Integrand& f, const SamplerSettings& s, const char* name,
                                const PixelPoints& where);

// Throws the message every pixel sampler gives for a bad resolution or spp.
void checkPixelSettings(const SamplerSettings& s, const char* name);

// The largest float below 1: where a computed coordinate rounds up to 1.
constexpr float kBelowOne = 0x1.fffffep-1f;

}  // namespace kdar
