// loop_subdiv.h — pbrt's "loopsubdiv" shape: a triangle mesh refined by Loop
// subdivision through OpenSubdiv (Debian's libosd-dev), its vertices moved to
// the limit surface as pbrt-v4's LoopSubdivide does.
#pragma once

#include <string>

#include "scene/scene.h"

namespace kdar {

// The most triangles a refinement may produce (each level quadruples them).
constexpr std::size_t kMaxSubdividedTriangles = std::size_t(1) << 26;

// `mesh` (validated triangles) refined `levels` times; throws kdar::Error with
// `context` for a topology OpenSubdiv refuses or a result beyond the limit.
TriangleMesh loopSubdivide(const TriangleMesh& mesh, int levels, const std::string& context);

}  // namespace kdar
