// kd_insert.comp — end of one round: insert the evaluated darts of each tree
// (stage 2: down from the stratum, with its weight), split at u2 with the
// children's errors (Eq. 5–8) and anisotropic vectors (paper §4, §5.2, §5.3;
// DESIGN.md §3 stage 2.3; kdtree/generation.h). C++ twin: cpu_reference/kdtree/kd_rounds.cpp
// (kdInsertRound, the same darts in one call); test: tests/kd_kernels_test.cpp.
// Invocation t = one tree, darts k0 .. k0+n-1 of the round (kdInsertDart in
// kdtree/insert.h; the host dispatches the round's darts in chunks in order,
// barrier between, and the last chunk ends the round): the tree's samples,
// nodes, heap, descriptor. Trees share nothing. A chunk of at most
// kInsertChunk darts keeps each invocation's loop count bounded (lavapipe's
// 65535-iteration limit, VULKAN-FACTS).
// New samples are placed at the tree's own count (sample base + count, the range
// allocated by count → prefix sum on the host): no atomic append anywhere.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/tree_split.h"
#include "kdtree/generation.h"
#include "kdtree/dart.h"
#include "kdtree/insert.h"

// kdRun.w = first dart k0 | (darts n << 16): this dispatch inserts darts
// k0 .. k0+n-1 of every tree, in order (the host keeps n small enough that an
// invocation's loops stay far below lavapipe's limit; the probe checks).
void main() {
    uint t = kdInvocation();
    if (t == KD_NONE) return;
    uint k0 = kdRun.w & 0xFFFFu, n = kdRun.w >> 16u;
    for (uint k = k0; k < k0 + n; ++k) kdInsertDart(t, k);
    if (k0 + n == P.ip.w) kdEndRound(t);
    kdCheckLoopLimit(t, KD_K_INSERT);
}
