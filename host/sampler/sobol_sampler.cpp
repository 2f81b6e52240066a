// sobol_sampler.cpp — Owen-scrambled Sobol points over all D dimensions, spp
// per pixel, box filter: the low-discrepancy baseline (issue "experiments",
// item 2). Sample j of pixel p is Sobol point j with every coordinate
// scrambled by its own seed rngUint(seed, p, 0, RNG_SCRAMBLE + d), so pixels
// are independent randomisations of one net: the estimator is unbiased and its
// variance is measured over seeds as for the random sampler. At spp = 2^m the
// x y offsets of a pixel are a (0, m, 2)-net and every dimension is stratified
// into spp intervals (tests/baseline_samplers_test.cpp).
#include "kdar/error.h"
#include "sampler/sobol_points.h"

namespace kdar {

RenderResult renderSobol(const Integrand& f, const SamplerSettings& s) {
    if (f.space().D() > sobol::kDims) throw Error("sobol sampler: at most 7 dimensions");
    return renderPixelSampler(f, s, "sobol", SobolPoints(s.seed, f.space().D()));
}

}  // namespace kdar
