// kd_noise.comp — kNN noise removal (paper §6.1; DESIGN.md reconstruction 2).
// C++ twin: cpu_reference/kdtree/kd_noise.cpp; test: tests/kd_kernels_test.cpp.
// Invocation s = one sample slot of the wave (all trees' allocated ranges, in
// order); its tree is found by binary search over the descriptors' sample bases
// (kdRun.z = trees). Slots past a tree's sample count do nothing. kdNoise reads
// positions, values and flags, never another verdict, and writes sout[s] only:
// independent of scheduling.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/noise.h"

void main() {
    uint s = kdInvocation();
    if (s == KD_NONE) return;
    uint t = kdTreeOf(s, KT_SAMPLE_BASE);
    uint sb = tree[t * KD_TREE_U + KT_SAMPLE_BASE];
    if (s - sb < tree[t * KD_TREE_U + KT_SAMPLE_COUNT]) kdNoise(t, s);
    kdCheckLoopLimit(t, KD_K_NOISE);
}
