// kd_config.h — settings → kernel parameters for the kd-tree sampler (paper §4–§5,
// DESIGN.md §2–§4), shared by stage 1, stage 2 and the tests.
#pragma once

#include <cstdint>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/integrand.h"
#include "kdar/sampler.h"
#include "sampler/image_scale.h"

namespace kdar::sampler {

struct KdConfig {
    int D = 2;
    float imageScale = 1.0f;   // s: x spans s·W, y spans s·H, others 1
    float scale[8] = {};       // scaled extent per dimension
    kd::KdParams params{};     // stage-2 parameters (split threshold u2, K darts)
    kd::KdParams stage1{};     // stage-1 parameters (split threshold u0, K = 1)
};

// Validates settings (kdar::Error on impossible values) and fills the parameters:
// phi = 16 pixels (scaled) × full extent of the other dims, delta = phi/2, a_max = 3,
// f~ floor = 1e-3, relative error floor 2^-20, Fdep only with lens dims and
// lensRadius, focalDistance > 0, Fmot only with t.
KdConfig makeConfig(const RenderSpace& space, const SamplerSettings& s);

// Whether stage-2 darts go straight to their pixels (KD_FLAG_DIRECT, insert.h):
// one generation, the density estimator, no noise removal and one try, where
// nothing but its pixel reads a stage-2 sample (Poisson tries space a dart
// against the darts in the tree), and at least 2 spp, where every pixel gets a
// dart (below, the fallback of a pixel without one spreads its leaves'
// samples, stage 2's included). Their records are kept (unlinked) only for the
// accuracy shadow, outside --mem.
// The same question at 2 spp or more (every condition but the spp).
inline bool directStage2AtTwoSpp(const SamplerSettings& s) {
    return s.generations == 1 && s.reconstruction == Reconstruction::Density && s.knn == 0 && s.dartTries == 1;
}
inline bool directStage2(const SamplerSettings& s) { return directStage2AtTwoSpp(s) && s.spp >= 2; }
// Whether stage 2 is steered (KD_FLAG_STEER, shaders/kdtree/steer.h): direct
// darts and s.steer. It then runs two generations whatever s.generations says
// (which must be 1: --generations G > 1 asks for the unsteered generations).
inline bool steeredStage2(const SamplerSettings& s) { return s.steer && directStage2(s); }
inline int stage2Generations(const SamplerSettings& s) { return steeredStage2(s) ? 2 : s.generations; }
inline bool storesStage2Samples(const SamplerSettings& s) { return !directStage2(s) || s.accuracyShadow; }

}  // namespace kdar::sampler
