// fnv.h — FNV-1a over 32-bit words, a word per step: the kd-tree sampler's
// sample hashes (per subspace, chained by id) and the stage-1 fingerprint a
// distributed render compares. One definition, so the chains agree wherever
// they are computed.
#pragma once

#include <cstdint>
#include <cstring>

namespace kdar::sampler {

constexpr uint64_t kFnvBasis = 1469598103934665603ull;
constexpr uint64_t fnvWord(uint64_t h, uint32_t v) { return (h ^ v) * 1099511628211ull; }
inline uint32_t floatBits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

}  // namespace kdar::sampler
