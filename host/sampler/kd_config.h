// kd_config.h — settings → kernel parameters for the kd-tree sampler (paper §4–§5,
// DESIGN.md §2–§4), shared by stage 1, stage 2 and the tests.
#pragma once

#include <cstdint>

#include "cpu_reference/kdtree/kd_wave.h"
#include "kdar/integrand.h"
#include "kdar/sampler.h"

namespace kdar::sampler {

struct KdConfig {
    int D = 2;
    float imageScale = 1.0f;   // s: x spans s·W, y spans s·H, others 1
    float scale[8] = {};       // scaled extent per dimension
    kd::KdParams params{};     // stage-2 parameters (split threshold u2, K darts)
    kd::KdParams stage1{};     // stage-1 parameters (split threshold u0, K = 1)
};

// Default s (DESIGN §2, MDAS): 1/16 when the space has t, else 1.
float defaultImageScale(const RenderSpace& space);

// Validates settings (kdar::Error on impossible values) and fills the parameters:
// phi = 16 pixels (scaled) × full extent of the other dims, delta = phi/2, a_max = 3,
// f~ floor = 1e-3, relative error floor 2^-20, Fdep only with lens dims and
// lensRadius, focalDistance > 0, Fmot only with t.
KdConfig makeConfig(const RenderSpace& space, const SamplerSettings& s);

// Whether stage 2 leaves its strata unsplit (KD_FLAG_KEEP_LEAVES): one generation,
// the density estimator and no noise removal, where nothing reads a split.
inline bool keepsStage2Leaves(const SamplerSettings& s) {
    return s.generations == 1 && s.reconstruction == Reconstruction::Density && s.knn == 0;
}

}  // namespace kdar::sampler
