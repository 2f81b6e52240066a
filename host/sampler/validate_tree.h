// validate_tree.h — structural checks of kd-trees in a wave (DESIGN.md §3):
// box containment, every sample in exactly one leaf, counts consistent,
// children tile their parent, own samples inside the core, and (stage 1) the
// leaves tile [0,1)^D. Host C++; throws kdar::Error naming the first violation.
#pragma once

#include <string>

#include "cpu_reference/kdtree/kd_wave.h"

namespace kdar::sampler {

// stage: text for the message ("stage 1", "stage 2 build", ...). unitRoot: the
// roots must be [0,1)^D (stage 1: then the leaves — the subspaces — tile it).
void validateWave(const kd::Wave& w, const std::string& stage, bool unitRoot);

}  // namespace kdar::sampler
