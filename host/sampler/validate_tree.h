// validate_tree.h — structural checks of kd-trees in a wave (DESIGN.md §3):
// box containment, every sample in exactly one leaf, counts consistent,
// children tile their parent, own samples inside the core, and (stage 1) the
// leaves tile [0,1)^D; no float array holds a denormal. Host C++; throws kdar::Error naming the first violation.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cpu_reference/kdtree/kd_wave.h"

namespace kdar::sampler {

// A denormal float in a wave's arrays: every float array, and the float
// mantissa words of the sub-image records.
struct DenormalAt {
    std::string array;
    std::size_t index;   // element of the array
    std::uint32_t stride;
    float value;
    std::string describe() const;
};
// The first `limit` denormals of w, in binding order (none: a clean wave).
std::vector<DenormalAt> denormalsIn(const kd::Wave& w, std::size_t limit = SIZE_MAX);

// stage: text for the message ("stage 1", "stage 2 build", ...). unitRoot: the
// roots must be [0,1)^D (stage 1: then the leaves — the subspaces — tile it).
void validateWave(const kd::Wave& w, const std::string& stage, bool unitRoot);

}  // namespace kdar::sampler
