// kd_plan.h — what the kd-tree sampler decides before stage 2 (paper §4–§5;
// DESIGN.md §3): stage 1, then for every subspace its tree spec (extended box,
// pixel rectangle, capacities), the stage-1 samples it starts from and the
// bytes it needs; and the grouping of subspaces into waves that fit --mem and
// the backend's largest buffer.
//
// The plan is a pure function of the integrand and the settings, so every
// worker of a distributed render (subspace_exchange.h) computes the same plan.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kdar/integrand.h"
#include "kdar/sampler.h"
#include "kdar/wave_backend.h"
#include "sampler/kd_config.h"
#include "sampler/stage1.h"

namespace kdar::sampler {

class AccuracyShadow;

struct PlannedSubspace {
    kd::TreeSpec spec;
    std::vector<uint32_t> initial;  // stage-1 sample indices in the extended box
    std::size_t bytes = 0;          // the tree's arrays and its share of the round scratch
};

struct KdPlan {
    KdConfig cfg;
    Stage1 s1;
    std::vector<PlannedSubspace> subspaces;  // id = index = stage-1 leaf order
    std::size_t accBytes = 0;    // the per-pixel accumulators of the image
    std::size_t fixedBytes = 0;  // accumulators + stage-1 samples: held for the whole render
    std::size_t avail = 0;       // what --mem leaves for a wave
    uint32_t darts = 64;         // K, darts per subspace per round (SamplerSettings::darts, or autoDarts)
    double stage1Seconds = 0.0, planSeconds = 0.0;
};

// K when SamplerSettings::darts is 0 and a dart has one try (then K changes
// neither the image nor the sample hash, only how the rounds are cut): the
// smallest power of two from 64 that gives a round's throw and trace
// dispatches kDartsPerDispatch darts (the trees of the smallest wave × K), at
// most 1024; halved while it would make a subspace too large for --mem or add
// a wave.
// A GPU is full from about 16k invocations; lavapipe pays a dispatch and a
// barrier per kernel of every round, so fewer, larger rounds help it too.
// With Poisson tries K stays 64 (there the darts of a round do not see each
// other, so K changes where they go).
inline constexpr uint32_t kMinAutoDarts = 64, kMaxDarts = 1024;
inline constexpr std::size_t kDartsPerDispatch = 16384;
uint32_t autoDarts(std::size_t treesPerWave);

// Stage 1 and the per-subspace plan. Throws MemoryBudgetError when --mem cannot
// hold the largest subspace, and kdar::Error when one subspace needs a buffer
// larger than the backend's largest buffer. `shadow` may be null.
KdPlan planKdRender(const Integrand& f, const SamplerSettings& s, const WaveBackend& backend, AccuracyShadow* shadow);

// The subspaces `ids` (ascending) as waves: consecutive ids while a wave fits
// the plan's memory, s.waveSubspaces and the largest buffer.
std::vector<std::vector<uint32_t>> planWaves(const KdPlan& plan, const SamplerSettings& s,
                                              const std::vector<uint32_t>& ids, std::uint64_t maxBufferBytes);

}  // namespace kdar::sampler
