// kd_waves.h — stage 2 and reconstruction of the kd-tree sampler over a list
// of subspaces, wave by wave on one backend (wave_backend.h): gather each
// tree's stage-1 samples, build, rounds, noise removal, splat; then hand each
// subspace's sub-image to `emit`, in ascending subspace order.
//
// A subspace's result depends only on its own inputs (the plan and its id),
// not on which wave or which worker ran it: that is what lets waves be sized
// by memory and shares be spread over workers without changing a bit.
#pragma once

#include <functional>
#include <vector>

#include "kdar/sampler.h"
#include "kdar/wave_backend.h"
#include "sampler/kd_plan.h"
#include "sampler/subspace_image.h"

namespace kdar::sampler {

// `progress(done, total)` after each wave (subspaces of `ids`), may be empty.
WaveTotals runKdWaves(const KdPlan& plan, const SamplerSettings& s, const std::vector<uint32_t>& ids,
                      WaveBackend& backend, AccuracyShadow* shadow,
                      const std::function<void(SubspaceImage&&)>& emit,
                      const std::function<void(size_t done, size_t total)>& progress);

}  // namespace kdar::sampler
