// stage1.h — stage 1 of the kd-tree sampler (paper §4, §5.4; DESIGN.md §3 stage 1):
// coarse uniform seeding, error-driven adaptive darts into one kd-tree over
// [0,1)^D, its leaves as subspaces, and their budgets. CPU only.
#pragma once

#include <cstdint>
#include <vector>

#include "kdar/integrand.h"
#include "kdar/sampler.h"
#include "sampler/budget.h"
#include "sampler/kd_config.h"

namespace kdar::sampler {

struct Subspace {
    uint32_t node = 0;      // stage-1 leaf
    float lo[8] = {}, hi[8] = {};
    uint64_t n = 0;         // stage-1 samples inside
    float log2err = 0, log2vol = 0;
    uint64_t budget = 0;    // Bi
};

struct Stage1 {
    InitialSizing sizing;
    uint64_t seeds = 0;
    float levelScale = 1.0f;  // KdParams fp.w for stage 2: 2^-e, e the exponent of the seeds' median |Y|
    kd::Wave wave;          // one tree (index 0) over [0,1)^D holding the NI samples
    kd::RoundStats rounds;
    std::vector<Subspace> subspaces;  // stage-1 leaves in node order: id = index
};

// Wraps an Integrand as the kernels' evaluator (one batch per call).
kd::EvalFn makeEval(const Integrand& f);

// Seeds ceil(NI/2) uniform points (RNG_SEEDING, stream 0, index i), evaluates
// them in one batch, takes the level scale from their median luminance, builds the tree (leaves of at most UΩ samples), then throws
// the remaining NI − seeds darts one per round into the largest-error leaf
// (same kernels as stage 2, stream 0xFFFFFFFF) and computes the budgets.
Stage1 runStage1(const Integrand& f, const SamplerSettings& s, const KdConfig& cfg);

// Stage-1 sample indices inside [lo, hi) (all dims), ascending.
std::vector<uint32_t> samplesInBox(const kd::Wave& w, const float* lo, const float* hi);
// The stage-1 leaf containing point p (for the "subspace" AOV).
uint32_t locateLeaf(const kd::Wave& w, const float* p);

}  // namespace kdar::sampler
