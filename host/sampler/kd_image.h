// kd_image.h — the kd-tree sampler's image from its sub-images (paper §6;
// docs/sampler.md "Reconstruction"). Sub-images may arrive in any order (a
// distributed render receives them as workers finish); each pixel's double
// accumulators sum them in ascending subspace order all the same, holding back
// the ones that come early, so the image is bitwise that of one process.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

#include "kdar/sampler.h"
#include "sampler/kd_plan.h"
#include "sampler/subspace_image.h"

namespace kdar::sampler {

class SubspaceAssembler {
public:
    SubspaceAssembler(int width, int height, size_t subspaces);
    // Throws kdar::Error for an id out of range, a repeat, or a rectangle
    // outside the image or unlike the plan's.
    void add(SubspaceImage&& image, const KdPlan& plan);
    bool complete() const { return next_ == subspaces_; }
    size_t folded() const { return next_; }
    std::size_t heldBytes() const { return heldBytes_; }        // early arrivals waiting now
    std::size_t peakHeldBytes() const { return peakHeldBytes_; }

    // The image, its AOVs and the sampler's figures; requires complete().
    RenderResult finish(const KdPlan& plan, const WaveTotals& totals);

private:
    void fold(const SubspaceImage& im);
    int W_, H_;
    size_t subspaces_, next_ = 0;
    std::vector<double> acc_;     // the accumulators of splat.h, summed over subspaces
    std::vector<uint32_t> spp_;
    std::map<uint32_t, SubspaceImage> early_;
    std::vector<bool> seen_;
    std::size_t heldBytes_ = 0, peakHeldBytes_ = 0;
    // Counters summed over subspaces, hashes chained in subspace order.
    uint64_t rejected_ = 0, outliers_ = 0, nonfinite_ = 0, dropped_ = 0, generations_ = 0, holes_ = 0, own_ = 0;
    uint64_t hash_, positionHash_;
};

}  // namespace kdar::sampler
