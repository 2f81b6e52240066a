// derive_space.h — which dimensions a scene needs, and why (DESIGN.md §2).
#pragma once

#include "kdar/render_space.h"
#include "scene/scene.h"

namespace kdar {

// x, y always; t when the camera or any shape moves while the shutter is open;
// u, v when the lens radius is > 0; ls, lt when any shape emits.
// The reasons name what switched each dimension on (with file:line).
RenderSpace deriveRenderSpace(const Scene& scene);

}  // namespace kdar
