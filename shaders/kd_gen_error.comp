// kd_gen_error.comp — generation pass step 1: every leaf's error (Eq. 5–8) with
// the values of the generations thrown so far visible (kdtree/generation.h;
// DESIGN.md §3 stage 2.2). C++ twin: cpu_reference/kdtree/kd_generation.cpp
// (generationPass); tests: tests/kd_kernels_test.cpp.
// Invocation n = one node slot of the wave (tree by binary search over
// KT_NODE_BASE). A leaf reads its own samples and its parent's statistics and
// writes only its own nstat: independent of scheduling. Steered (steer.h):
// invocation n = one pixel record of the wave (tree by KT_IMG_BASE), which
// reads its neighbours' records and writes only its own error word.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/generation.h"

void main() {
    uint n = kdInvocation();
    if (n == KD_NONE) return;
    uint t;
    if (kdSteered()) {
        t = kdTreeOf(n, KT_IMG_BASE);
        uint r = n - tree[t * KD_TREE_U + KT_IMG_BASE];
        if (r < tree[t * KD_TREE_U + KT_PW] * tree[t * KD_TREE_U + KT_PH]) kdGenPixelError(t, r);
    } else {
        t = kdTreeOf(n, KT_NODE_BASE);
        if (n - tree[t * KD_TREE_U + KT_NODE_BASE] < tree[t * KD_TREE_U + KT_NODE_COUNT]) kdGenLeafError(t, n);
    }
    kdCheckLoopLimit(t, KD_K_GENERATION);
}
