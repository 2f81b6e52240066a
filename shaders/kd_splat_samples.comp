// kd_splat_samples.comp — splat step 1: per-pixel sample counts, outlier and
// non-finite counts (paper §6.2; DESIGN.md reconstruction 3). C++ twin: cpu_reference/kdtree/kd_splat.cpp (kdSplatTree);
// test: tests/kd_kernels_test.cpp.
// Invocation s = one sample slot of the wave (tree by binary search, kdRun.z =
// trees); slots past a tree's count do nothing. Writes sspp and descriptor
// counters by integer atomicAdd: exact and commutative, so the
// result does not depend on scheduling.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/splat.h"

void main() {
    uint s = kdInvocation();
    if (s == KD_NONE) return;
    uint t = kdTreeOf(s, KT_SAMPLE_BASE);
    if (s - tree[t * KD_TREE_U + KT_SAMPLE_BASE] < tree[t * KD_TREE_U + KT_SAMPLE_COUNT]) kdSplatSample(t, s);
    kdCheckLoopLimit(t, KD_K_SPLAT_SAMPLES);
}
