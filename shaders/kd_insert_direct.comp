// kd_insert_direct.comp — kd_insert for direct darts (KD_FLAG_DIRECT, one
// generation): each evaluated dart of a tree's round goes straight into its
// pixel's accumulators (kdInsertDirect); nothing descends, is stored or split.
// C++ twin: cpu_reference/kdtree/kd_rounds.cpp (kdInsertRound, which takes the
// same kdInsertDirect path); test: tests/kd_kernels_test.cpp.
// Invocation t = one tree, darts k0 .. k0+n-1 of the round in order (as
// kd_insert). A kernel of its own because llvmpipe runs every branch of a
// width-1 invocation's code, taken or not: kd_insert's splitting code made a
// direct insert 20x slower on lavapipe (docs/vulkan.md).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/tree_split.h"
#include "kdtree/generation.h"
#include "kdtree/dart.h"
#include "kdtree/insert.h"

// kdRun.w = first dart k0 | (darts n << 16), as kd_insert.
void main() {
    uint t = kdInvocation();
    if (t == KD_NONE) return;
    uint k0 = kdRun.w & 0xFFFFu, n = kdRun.w >> 16u;
    for (uint k = k0; k < k0 + n; ++k) {
        uint j = kdTakeDart(t, k);
        if (j != KD_NONE) kdInsertDirect(t, j);
    }
    if (k0 + n == P.ip.w) kdEndRound(t);
    kdCheckLoopLimit(t, KD_K_INSERT);
}
