// kd_throw.comp — anisotropic radius-varying Poisson dart throwing (paper §5.1,
// §5.3, Eq. 2–4; DESIGN.md §4). C++ twin: cpu_reference/kdtree/kd_rounds.cpp
// (kdThrowDart); test: tests/kd_kernels_test.cpp.
// Invocation j = one dart slot tree·K + k (kdThrowDart in kdtree/dart.h). Reads
// the tree as kd_select left it, writes dpos[j], ddat[j] only: darts of a round
// are tested against the tree (samples of their own generation), never against
// each other, so slot order and work-group size do not matter.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/generation.h"
#include "kdtree/dart.h"

void main() {
    uint j = kdInvocation();
    if (j == KD_NONE) return;
    kdThrowDart(j);
    kdCheckLoopLimit(j / P.ip.w, KD_K_THROW);
}
