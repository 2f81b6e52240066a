// kd_select.comp — start of one round: each tree fills up to K dart slots, with
// the leaves of largest error (stage 1, paper §5.2) or the next strata of its
// generation's plan (stage 2, kdtree/generation.h; DESIGN.md §3 stage 2.2).
// C++ twin: cpu_reference/kdtree/kd_rounds.cpp (kdSelect); test: tests/kd_kernels_test.cpp.
// Invocation t = one tree (kdSelect in kdtree/insert.h). Buffers: tree t's heap or
// plan, descriptor and dart slots t·K .. t·K+K-1. Trees share nothing: the result is
// independent of scheduling. A tree that is done selects nothing and changes
// nothing, so extra lock-step rounds are no-ops.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/tree_split.h"
#include "kdtree/generation.h"
#include "kdtree/dart.h"
#include "kdtree/insert.h"

void main() {
    uint t = kdInvocation();
    if (t == KD_NONE) return;
    kdSelect(t);
    kdCheckLoopLimit(t, KD_K_SELECT);
}
