// bvh_build.cpp — rtcBuildBVH callbacks building kdar's nodes, then a
// depth-first flattening into GpuBvhNode (see bvh_build.h).
#include "tracer/bvh_build.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include "kdar/error.h"
#include "tracer/embree_device.h"

namespace kdar {
namespace {

struct BuildNode {
    bool leaf;
};
struct InnerNode : BuildNode {
    BuildNode* child[2];
    RTCBounds bounds[2];
    unsigned count;
};
struct LeafNode : BuildNode {
    unsigned count;
    unsigned ids[1];  // really `count` entries
};

void* createNode(RTCThreadLocalAllocator alloc, unsigned int numChildren, void*) {
    void* mem = rtcThreadLocalAlloc(alloc, sizeof(InnerNode), 16);
    InnerNode* n = new (mem) InnerNode;
    n->leaf = false;
    n->count = numChildren;
    n->child[0] = n->child[1] = nullptr;
    return n;
}

void setChildren(void* node, void** children, unsigned int numChildren, void*) {
    InnerNode* n = static_cast<InnerNode*>(node);
    for (unsigned i = 0; i < numChildren && i < 2; ++i) n->child[i] = static_cast<BuildNode*>(children[i]);
}

void setBounds(void* node, const RTCBounds** bounds, unsigned int numChildren, void*) {
    InnerNode* n = static_cast<InnerNode*>(node);
    for (unsigned i = 0; i < numChildren && i < 2; ++i) n->bounds[i] = *bounds[i];
}

void* createLeaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, size_t numPrims, void*) {
    size_t bytes = sizeof(LeafNode) + (numPrims > 0 ? numPrims - 1 : 0) * sizeof(unsigned);
    void* mem = rtcThreadLocalAlloc(alloc, bytes, 16);
    LeafNode* n = new (mem) LeafNode;
    n->leaf = true;
    n->count = unsigned(numPrims);
    for (size_t i = 0; i < numPrims; ++i) n->ids[i] = prims[i].primID;
    return n;
}

struct Box {
    glm::vec3 lo{INFINITY}, hi{-INFINITY};
};

// A few ulps of slack so that the slab test never rejects a triangle on the box face.
shader::GpuBvhNode makeNode(const Box& b) {
    float m = std::max({std::fabs(b.lo.x), std::fabs(b.lo.y), std::fabs(b.lo.z), std::fabs(b.hi.x),
                        std::fabs(b.hi.y), std::fabs(b.hi.z)});
    float pad = m * 1e-6f + 1e-12f;
    shader::GpuBvhNode n{};
    n.lo = glm::vec4(b.lo - pad, 0.0f);
    n.hi = glm::vec4(b.hi + pad, 0.0f);
    return n;
}

Box toBox(const RTCBounds& r) {
    Box b;
    b.lo = glm::vec3(r.lower_x, r.lower_y, r.lower_z);
    b.hi = glm::vec3(r.upper_x, r.upper_y, r.upper_z);
    return b;
}

void flatten(const BuildNode* node, const Box& box, int depth, BvhBuild& out) {
    out.depth = std::max(out.depth, depth);
    if (depth >= TR_BVH_STACK - 1)
        throw Error("BVH deeper than the traversal stack (" + std::to_string(TR_BVH_STACK) + ")");
    if (!node->leaf) {
        const InnerNode* in = static_cast<const InnerNode*>(node);
        if (in->count == 1) return flatten(in->child[0], toBox(in->bounds[0]), depth, out);
    }
    size_t index = out.nodes.size();
    out.nodes.push_back(makeNode(box));
    if (node->leaf) {
        const LeafNode* lf = static_cast<const LeafNode*>(node);
        out.nodes[index].meta = glm::uvec4(unsigned(out.order.size()), lf->count, 0u, 0u);
        for (unsigned i = 0; i < lf->count; ++i) out.order.push_back(lf->ids[i]);
        return;
    }
    const InnerNode* in = static_cast<const InnerNode*>(node);
    Box b0 = toBox(in->bounds[0]), b1 = toBox(in->bounds[1]);
    glm::vec3 dc = glm::abs((b1.lo + b1.hi) - (b0.lo + b0.hi));
    unsigned axis = dc.x >= dc.y && dc.x >= dc.z ? 0u : (dc.y >= dc.z ? 1u : 2u);
    // Near child first needs: left child = smaller centroid along the axis.
    int first = (b0.lo[axis] + b0.hi[axis]) <= (b1.lo[axis] + b1.hi[axis]) ? 0 : 1;
    flatten(in->child[first], first == 0 ? b0 : b1, depth + 1, out);
    out.nodes[index].meta = glm::uvec4(unsigned(out.nodes.size()), 0u, axis, 0u);
    flatten(in->child[1 - first], first == 0 ? b1 : b0, depth + 1, out);
}

}  // namespace

BvhBuild buildTriangleBvh(const std::vector<glm::vec3>& positions, const std::vector<glm::uvec3>& triangles) {
    BvhBuild out;
    if (triangles.empty()) return out;
    std::vector<RTCBuildPrimitive> prims(triangles.size());
    Box root;
    for (size_t i = 0; i < triangles.size(); ++i) {
        glm::vec3 a = positions[triangles[i].x], b = positions[triangles[i].y], c = positions[triangles[i].z];
        glm::vec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
        prims[i] = RTCBuildPrimitive{lo.x, lo.y, lo.z, 0u, hi.x, hi.y, hi.z, unsigned(i)};
        root.lo = glm::min(root.lo, lo);
        root.hi = glm::max(root.hi, hi);
    }
    RTCBVH bvh = rtcNewBVH(embreeDevice());
    RTCBuildArguments args = rtcDefaultBuildArguments();
    args.byteSize = sizeof(args);
    args.buildFlags = RTC_BUILD_FLAG_NONE;
    args.buildQuality = RTC_BUILD_QUALITY_MEDIUM;
    args.maxBranchingFactor = 2;
    args.maxDepth = 48;
    args.sahBlockSize = 1;
    args.minLeafSize = 1;
    args.maxLeafSize = 4;
    args.traversalCost = 1.0f;
    args.intersectionCost = 1.0f;
    args.bvh = bvh;
    args.primitives = prims.data();
    args.primitiveCount = prims.size();
    args.primitiveArrayCapacity = prims.size();
    args.createNode = createNode;
    args.setNodeChildren = setChildren;
    args.setNodeBounds = setBounds;
    args.createLeaf = createLeaf;
    args.splitPrimitive = nullptr;
    args.buildProgress = nullptr;
    args.userPtr = nullptr;
    void* rootNode = rtcBuildBVH(&args);
    if (!rootNode) {
        rtcReleaseBVH(bvh);
        throw Error("Embree: rtcBuildBVH failed (error " + std::to_string(int(rtcGetDeviceError(embreeDevice()))) + ")");
    }
    try {
        flatten(static_cast<BuildNode*>(rootNode), root, 0, out);
    } catch (...) {
        rtcReleaseBVH(bvh);
        throw;
    }
    rtcReleaseBVH(bvh);
    return out;
}

}  // namespace kdar
