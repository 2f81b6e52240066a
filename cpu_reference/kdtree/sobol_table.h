// sobol_table.h — the 7 × 32 Sobol direction numbers as the kernels read them
// (kdtree_abi.h KD_B_SOBOL: dart.h kdSobolPoint, entry dim·32 + k), filled once
// from shaders/lds.h kdSobolDirection, the recurrence's one definition. The
// CPU reference points Kernels::ksobol at it, the Vulkan backend uploads it,
// and the host's sobol sampler (host/sampler/sobol.h) reads it too.
#pragma once

#include <cstdint>

namespace kdar::kd {

const std::uint32_t* sobolDirections();  // KD_SOBOL_TABLE_WORDS (kdtree_abi.h) entries

}  // namespace kdar::kd
