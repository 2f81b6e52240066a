// kd_push.glsl — the KdPush block (kdtree_abi.h) as GLSL push constants, the
// work-group width, and the invocation → record mapping shared by the kd kernels.
// The members P and kdRun are visible under these names, as P is in the C++
// kernel struct. Every kd kernel except kd_trace includes it after kd_bindings.glsl.
layout(std430, push_constant) uniform KdPushBlock {
    KdParams P;
    uvec4 kdRun;
};

// The width is a specialization constant chosen per device by the host
// (host/vk_kdtree/): results never depend on it.
layout(local_size_x_id = 0) in;

// The invocation index of this dispatch (kdRun.y: the first of a split dispatch);
// KD_NONE past the end.
uint kdInvocation() {
    uint i = gl_GlobalInvocationID.x + kdRun.y;
    return gl_GlobalInvocationID.x < kdRun.x ? i : KD_NONE;
}

// The tree (of kdRun.z trees) whose range [descriptor field, next tree's) holds
// record r: binary search over a field the host filled by prefix sum.
uint kdTreeOf(uint r, uint field) {
    uint lo = 0u, hi = kdRun.z;
    while (hi - lo > 1u) {
        uint mid = lo + (hi - lo) / 2u;
        if (tree[mid * KD_TREE_U + field] <= r) lo = mid;
        else hi = mid;
    }
    return lo;
}

#include "kd_loop_probe.glsl"
