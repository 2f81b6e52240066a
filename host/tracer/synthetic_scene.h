// synthetic_scene.h — programmatic test/benchmark scenes (no parser): random
// triangles in a few meshes plus random spheres, optionally moving, lit by a
// point light and (optionally) an emitting sphere.
#pragma once

#include <cstdint>

#include "scene/scene.h"

namespace kdar {

struct SyntheticSceneOptions {
    int triangles = 300;      // spread over `meshes` instances
    int meshes = 4;
    int spheres = 40;
    bool moving = false;      // every shape translates and scales over [0, 1]
    bool rotating = false;    // with `moving`: the rotation changes too
    bool areaLight = true;    // one of the spheres emits
    std::uint32_t seed = 1;
};

// Shapes live in about [-6, 6]^3; the camera sits at (0, 2, -18) looking at the origin.
Scene makeSyntheticScene(const SyntheticSceneOptions& options);

}  // namespace kdar
