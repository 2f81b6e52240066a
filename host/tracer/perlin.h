// perlin.h — Perlin's permutation table, which the noise textures
// (shaders/tracer/noise.h) read from kdarImages as 256 floats.
#pragma once

#include <array>
#include <cstdint>

namespace kdar {

const std::array<std::uint8_t, 256>& perlinPermutation();

}  // namespace kdar
