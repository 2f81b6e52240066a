// stratified_sampler.cpp — jittered strata, padded across dimension groups:
// the stratified baseline (issue "experiments", item 2), as pbrt's
// StratifiedSampler pads its 1-D and 2-D strata.
//
// The render space's dimensions are grouped as the scene produces them: image
// (x, y), time (t), lens (u, v), light (ls, lt). A 2-D group splits the unit
// square into nx × ny = spp cells (nx the largest divisor of spp up to √spp:
// square for square spp, 1 × spp for a prime); a 1-D group into spp intervals.
// Sample j of pixel p takes cell permute(j) of each group, a permutation of
// 0..spp-1 of its own per pixel and group (Kensler's hash permutation), so the
// groups' strata are not correlated, and a uniform jitter inside the cell.
// Every group's marginal is then stratified exactly and the estimator is
// unbiased; nothing is shared between pixels.
#include <algorithm>
#include <vector>

#include "kdar/error.h"
#include "sampler/pixel_sampler.h"
#include "sampler/sampler_rng.h"
#include "sampler/stratified.h"

namespace kdar {
namespace {

struct Group {
    int dims[2];  // indices into a sample; dims[1] = -1 for a 1-D group
};

class StratifiedPoints final : public PixelPoints {
public:
    StratifiedPoints(uint32_t seed, const RenderSpace& space, uint32_t spp)
        : seed_(seed), spp_(spp), nx_(stratified::columnsFor(spp)) {
        const auto add = [&](Dim a, Dim b) {
            const int ia = space.indexOf(a), ib = space.indexOf(b);
            if (ia >= 0) groups_.push_back({{ia, ib}});
        };
        add(Dim::X, Dim::Y);
        add(Dim::Time, Dim::Time);
        add(Dim::LensU, Dim::LensV);
        add(Dim::LightS, Dim::LightT);
        for (Group& g : groups_)
            if (g.dims[1] == g.dims[0]) g.dims[1] = -1;
    }

    void point(uint32_t pixel, uint32_t j, float* p) const override {
        for (size_t g = 0; g < groups_.size(); ++g) {
            const uint32_t purpose = RNG_STRATA + 4u * uint32_t(g);  // + 0 permutation, + 1 and + 2 jitter
            const uint32_t cell = stratified::permute(j, spp_, shader::rngUint(seed_, pixel, 0u, purpose));
            const float r0 = shader::rngFloat(seed_, pixel, j, purpose + 1u);
            const Group& grp = groups_[g];
            if (grp.dims[1] < 0) {
                p[grp.dims[0]] = stratified::inCell(cell, r0, spp_);
            } else {
                const float r1 = shader::rngFloat(seed_, pixel, j, purpose + 2u);
                p[grp.dims[0]] = stratified::inCell(cell % nx_, r0, nx_);
                p[grp.dims[1]] = stratified::inCell(cell / nx_, r1, spp_ / nx_);
            }
        }
    }

private:
    uint32_t seed_, spp_, nx_;
    std::vector<Group> groups_;
};

}  // namespace

RenderResult renderStratified(const Integrand& f, const SamplerSettings& s) {
    if (s.spp <= 0) throw Error("stratified sampler: spp must be at least 1");
    return renderPixelSampler(f, s, "stratified", StratifiedPoints(s.seed, f.space(), uint32_t(s.spp)));
}

}  // namespace kdar
