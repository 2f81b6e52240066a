// loop_subdiv.h — pbrt's "loopsubdiv" shape: a triangle mesh refined by Loop
// subdivision with pbrt-v4's own rules (its LoopSubdivide), its vertices
// moved to the limit surface and given the limit surface's normals.
//
// pbrt-v4's rules (Warren's weights): an interior vertex of valence n keeps
// 1 − nβ of itself and β of each neighbour, β = 3/16 for n = 3, else 3/(8n);
// a boundary vertex 3/4 of itself and 1/8 of each boundary neighbour; an
// interior edge's new vertex 3/8 of its ends and 1/8 of the two opposite
// vertices, a boundary edge's the midpoint. The limit: an interior vertex
// (1 − nγ) of itself and γ of each neighbour, γ = 1/(n + 3/(8β)); a boundary
// vertex 3/5 and 1/5. Normals: the cross product of the limit tangents
// (pbrt's S and T, not normalised), against the winding as pbrt's clockwise
// rings make them (so, through pbrt's FaceForward, the surface's outside is
// the winding's back, as in pbrt). Where the weights coincide
// (regular interior vertices, valence 6) these are also OpenSubdiv's Loop
// rules: tests/loop_subdiv_test.cpp checks the two against each other there.
#pragma once

#include <string>

#include "scene/scene.h"

namespace kdar {

// The most triangles a refinement may produce (each level quadruples them).
constexpr std::size_t kMaxSubdividedTriangles = std::size_t(1) << 26;

// `mesh` (validated triangles) refined `levels` times and moved to the limit
// surface; throws kdar::Error with `context` for a mesh that is not a
// consistently oriented manifold (an edge of more than two faces, a vertex
// whose faces do not form one fan) or a result beyond the limit.
TriangleMesh loopSubdivide(const TriangleMesh& mesh, int levels, const std::string& context);

}  // namespace kdar
