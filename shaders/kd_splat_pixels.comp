// kd_splat_pixels.comp — splat step 3: one pixel of a tree's sub-image sums the
// leaves whose cells overlap it (density or cells estimator, fallback, cover,
// error) into its accumulators (paper §6, §6.2; DESIGN.md reconstruction;
// docs/sampler.md "Reconstruction"). C++ twin: cpu_reference/kdtree/kd_splat.cpp
// (kdSplatTree); tests: tests/kd_kernels_test.cpp, tests/kd_accum_test.cpp.
// Invocation i = one pixel of the wave's sub-images (tree by binary search over
// KT_IMG_BASE). It walks its tree in one fixed order and writes only its own
// pixel record: no atomics, no float accumulation across invocations, so the
// sub-images do not depend on scheduling. The host gathers them in subspace
// order (sampler/kdtree_sampler.cpp), the same code for both paths.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/splat.h"

void main() {
    uint i = kdInvocation();
    if (i == KD_NONE) return;
    uint t = kdTreeOf(i, KT_IMG_BASE);
    uint p = i - tree[t * KD_TREE_U + KT_IMG_BASE];
    if (p < tree[t * KD_TREE_U + KT_PW] * tree[t * KD_TREE_U + KT_PH]) kdSplatPixel(t, p);
    kdCheckLoopLimit(t, KD_K_SPLAT_PIXELS);
}
