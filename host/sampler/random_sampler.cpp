// random_sampler.cpp — independent uniform samples with a box filter: the
// baseline and the reference renderer (issue "Foundation", item 6).
//
// Coordinate d of sample j of pixel p is rngFloat(seed, p, j, RNG_SAMPLE_DIM + d):
// counter-based, so any sample can be regenerated alone.
#include "sampler/pixel_sampler.h"
#include "sampler/sampler_rng.h"

namespace kdar {
namespace {

class RandomPoints final : public PixelPoints {
public:
    RandomPoints(uint32_t seed, int D) : seed_(seed), D_(D) {}
    void point(uint32_t pixel, uint32_t j, float* p) const override {
        for (int d = 0; d < D_; ++d) p[d] = shader::rngFloat(seed_, pixel, j, RNG_SAMPLE_DIM + uint32_t(d));
    }

private:
    uint32_t seed_;
    int D_;
};

}  // namespace

RenderResult renderRandom(const Integrand& f, const SamplerSettings& s) {
    return renderPixelSampler(f, s, "random", RandomPoints(s.seed, f.space().D()));
}

}  // namespace kdar
