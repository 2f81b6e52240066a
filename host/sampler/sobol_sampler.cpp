// sobol_sampler.cpp — Owen-scrambled Sobol points over all D dimensions, spp
// per pixel, box filter: the low-discrepancy baseline (issue "experiments",
// item 2). Sample j of pixel p is Sobol point j with every coordinate
// scrambled by its own seed rngUint(seed, p, 0, RNG_SCRAMBLE + d), so pixels
// are independent randomisations of one net: the estimator is unbiased and its
// variance is measured over seeds as for the random sampler. At spp = 2^m the
// x y offsets of a pixel are a (0, m, 2)-net and every dimension is stratified
// into spp intervals (tests/sobol_sampler_test.cpp).
#include "cpu_reference/glsl_shim.h"
#include "kdar/error.h"
#include "sampler/pixel_sampler.h"
#include "sampler/sobol.h"

namespace kdar {
namespace shader {
using namespace kdar::glsl;
#include "shaders/rng.h"
}  // namespace shader

namespace {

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

}  // namespace

RenderResult renderSobol(const Integrand& f, const SamplerSettings& s) {
    if (f.space().D() > sobol::kDims) throw Error("sobol sampler: at most 7 dimensions");
    return renderPixelSampler(f, s, "sobol", SobolPoints(s.seed, f.space().D()));
}

}  // namespace kdar
