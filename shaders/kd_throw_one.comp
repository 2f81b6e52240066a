// kd_throw_one.comp — kd_throw with one try per dart (the default, --tries 1):
// each dart is its stratum's next Owen-scrambled Sobol point, or uniform in its
// leaf ∩ core in stage 1 (paper §5.1 Eq. 4; docs/sampler.md "Darts"). C++ twin:
// cpu_reference/kdtree/kd_rounds.cpp (kdThrowDart, which takes this path for
// one try); test: tests/kd_kernels_test.cpp.
// Invocation j = one dart slot tree·K + k (kdThrowOneTry in kdtree/dart.h), or
// the dart list's entry j (below):
// reads the tree as kd_select left it, writes dpos[j], ddat[j].z only, so slot
// order and work-group size do not matter. A kernel of its own because
// llvmpipe runs the code of branches no lane takes: kd_throw's Poisson search
// would run for every dart (docs/vulkan.md, "Branches on lavapipe").
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/generation.h"
#include "kdtree/dart.h"

// kdRun.w = KD_LISTED: invocation i throws the dart list's entry i (the
// selected slots, kd_trace_list.comp, dispatched indirectly); else slot j = i.
void main() {
    uint j;
    if (kdRun.w == KD_LISTED) {
        if (gl_GlobalInvocationID.x >= dlist[KD_DLIST_COUNT]) return;
        j = dlist[KD_DLIST_HEAD + gl_GlobalInvocationID.x];
    } else {
        j = kdInvocation();
        if (j == KD_NONE) return;
    }
    kdThrowOneTry(j);
    kdCheckLoopLimit(j / P.ip.w, KD_K_THROW);
}
