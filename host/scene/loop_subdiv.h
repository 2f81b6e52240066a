// loop_subdiv.h — pbrt's "loopsubdiv" shape: a triangle mesh refined by Loop
// subdivision through OpenSubdiv (Debian's libosd-dev), its vertices moved to
// the limit surface, as pbrt-v4's LoopSubdivide does. OpenSubdiv uses Loop's
// original vertex weights and exact limit masks (a boundary vertex's limit is
// 1/6, 2/3, 1/6 of its boundary neighbourhood); pbrt-v4's own implementation
// uses Warren's β = 3/(8n) and a 1/5, 3/5, 1/5 boundary limit, so the two
// surfaces differ slightly near extraordinary and boundary vertices (recorded
// as an approximation by the parser).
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
