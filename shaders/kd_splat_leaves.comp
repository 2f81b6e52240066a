// kd_splat_leaves.comp — splat step 2: survivor counts of every subtree (paper
// §6.1–6.2: cells of leaves without survivors merge into their siblings).
// C++ twin: cpu_reference/kdtree/kd_splat.cpp (kdSplatTree); test:
// tests/kd_kernels_test.cpp.
// Invocation n = one node slot of the wave (tree by binary search over node
// bases); a leaf adds its survivor count to itself and each ancestor in
// heapNode (zeroed by the host before) with integer atomicAdd: exact and
// commutative, so the counts do not depend on scheduling.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/splat.h"

void main() {
    uint n = kdInvocation();
    if (n == KD_NONE) return;
    uint t = kdTreeOf(n, KT_NODE_BASE);
    if (n - tree[t * KD_TREE_U + KT_NODE_BASE] < tree[t * KD_TREE_U + KT_NODE_COUNT]) kdSplatLeafCount(t, n);
    kdCheckLoopLimit(t, KD_K_SPLAT_LEAVES);
}
