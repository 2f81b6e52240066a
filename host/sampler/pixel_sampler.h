// pixel_sampler.h — the driver shared by the non-adaptive samplers (random,
// sobol, stratified): spp samples per pixel, each pixel the box-filtered mean
// of its finite samples. A sampler supplies only where sample j of a pixel
// lies; the batching, evaluation, reduction, non-finite handling and stats are
// here once, so the baselines differ in their points and nothing else.
#pragma once

#include <cstdint>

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

// Renders f with samples at `where`, spp per pixel. `name` is the sampler's CLI name,
// used in messages.
RenderResult renderPixelSampler(const Integrand& f, const SamplerSettings& s, const char* name,
                                const PixelPoints& where);

// The largest float below 1: where a computed coordinate rounds up to 1.
constexpr float kBelowOne = 0x1.fffffep-1f;

}  // namespace kdar
