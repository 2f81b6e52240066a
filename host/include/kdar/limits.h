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
// World-space coordinates of shapes (over their motion), point lights and the
// camera's lens, and the lens radius: Embree traces ray origins up to 1.844e18
// only (and aborts beyond); hit points and shadow-ray origins stay below it.
constexpr float kMaxSceneCoordinate = 1e18f;
// Mesh vertex coordinates (object space): the ray-triangle test multiplies
// three lengths, which must stay below FLT_MAX.
constexpr float kMaxMeshCoordinate = 1e12f;
// The smallest shape (the largest side of its world box; 0, a mesh of
// coincident points, is allowed and never hit): its squared lengths and the
// products of three stay normal floats, so that no denormal reaches a test.
constexpr float kMinShapeSize = 1e-12f;

}  // namespace kdar
