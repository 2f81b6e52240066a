// limits.h — the ranges kdar guarantees (docs/limits.md), in one place for the
// CLI, the scene loader, the film and the samplers. Beyond them kdar refuses
// the input with a message naming the value; it never truncates.
#pragma once

#include <cstdint>

namespace kdar {

// Image coordinates are computed in float as (x + u) / W: exact below 2^24.
constexpr long long kMaxImageSide = 1LL << 24;
// Pixel indices, AOVs and EXR data windows: 2^28 pixels (about 1 GiB per float channel).
constexpr long long kMaxImagePixels = 1LL << 28;
// Film memory estimated per pixel before a render (RGB, AOVs, per-pixel accumulators).
constexpr std::uint64_t kFilmBytesPerPixel = 128;

}  // namespace kdar
