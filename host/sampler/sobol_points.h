// sobol_points.h — the sobol sampler's points (sobol_sampler.cpp), shared with
// the mitchell sampler, whose pixels continue the same sequences.
#pragma once

#include "sampler/pixel_sampler.h"
#include "sampler/sampler_rng.h"
#include "sampler/sobol.h"

namespace kdar {

// Sample j of pixel p: Sobol point j, coordinate d Owen-scrambled by
// rngUint(seed, p, 0, RNG_SCRAMBLE + d).
class SobolPoints final : public PixelPoints {
public:
    SobolPoints(uint32_t seed, int D) : seed_(seed), D_(D) {}
    void point(uint32_t pixel, uint32_t j, float* p) const override {
        for (int d = 0; d < D_; ++d) {
            const uint32_t scramble = shader::rngUint(seed_, pixel, 0u, RNG_SCRAMBLE + uint32_t(d));
            p[d] = shader::rngToUnitFloat(sobol::owenScramble(sobol::sample(j, d), scramble));
        }
    }

private:
    uint32_t seed_;
    int D_;
};

}  // namespace kdar
