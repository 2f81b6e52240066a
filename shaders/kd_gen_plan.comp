// kd_gen_plan.comp — generation pass step 2: each tree opens its next
// generation: strata, their darts by cumulative rounding, the generation's size
// (kdtree/generation.h; DESIGN.md §3 stage 2.2). C++ twin:
// cpu_reference/kdtree/kd_generation.cpp (generationPass); tests:
// tests/kd_kernels_test.cpp.
// Invocation t = one tree: it walks its own strata in order (its leaves, or
// steered its pixel records in Morton order) and writes only its plan (nplan,
// heapKey and heapNode at its node base, steered at its pixel-record base, and
// then its pixels' KD_IMG_STEER words) and descriptor: trees share nothing.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/generation.h"

void main() {
    uint t = kdInvocation();
    if (t == KD_NONE) return;
    kdGenPlan(t);
    kdCheckLoopLimit(t, KD_K_GENERATION);
}
