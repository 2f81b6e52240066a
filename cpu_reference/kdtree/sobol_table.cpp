// sobol_table.cpp — see sobol_table.h.
#include "cpu_reference/kdtree/sobol_table.h"

#include <array>

#include "cpu_reference/kdtree/kernels.h"

namespace kdar::kd {

static_assert(KD_SOBOL_TABLE_WORDS == KD_SOBOL_DIMS * 32u, "one entry per dimension and bit (kdtree_abi.h, lds.h)");

const std::uint32_t* sobolDirections() {
    static const std::array<std::uint32_t, KD_SOBOL_TABLE_WORDS> table = [] {
        std::array<std::uint32_t, KD_SOBOL_TABLE_WORDS> t{};
        for (uint32_t d = 0; d < KD_SOBOL_DIMS; ++d)
            for (uint32_t k = 0; k < 32u; ++k) t[d * 32u + k] = kdSobolDirection(d, k);
        return t;
    }();
    return table.data();
}

}  // namespace kdar::kd
