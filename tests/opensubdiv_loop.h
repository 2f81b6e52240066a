// opensubdiv_loop.h — OpenSubdiv's Loop subdivision, a reference for tests.
#pragma once

#include "scene/scene.h"

namespace kdar::test {

// `mesh` refined `levels` times by OpenSubdiv's Loop scheme (boundaries as
// creases) and moved to its limit surface, with its limit normals.
TriangleMesh openSubdivLoop(const TriangleMesh& mesh, int levels);

}  // namespace kdar::test
