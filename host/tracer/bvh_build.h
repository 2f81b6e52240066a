// bvh_build.h — a triangle mesh's BVH, built by Embree's rtcBuildBVH (SAH,
// RTC_BUILD_QUALITY_MEDIUM, binary, ≤ 4 triangles per leaf) into kdar's own
// nodes, flattened depth-first into the std430 GpuBvhNode layout (scene_abi.h).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "tracer/shader_kernels.h"

namespace kdar {

struct BvhBuild {
    // Indices are local: inner meta.x = right child in `nodes`, leaf meta.x =
    // first entry of `order`. Boxes are padded by a few ulps.
    std::vector<shader::GpuBvhNode> nodes;
    std::vector<std::uint32_t> order;  // triangle indices in leaf order
    int depth = 0;                     // levels below the root
};

// Empty mesh → empty result. Throws kdar::Error if the tree would exceed the
// traversal stack (TR_BVH_STACK).
BvhBuild buildTriangleBvh(const std::vector<glm::vec3>& positions, const std::vector<glm::uvec3>& triangles);

}  // namespace kdar
