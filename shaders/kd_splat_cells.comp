// kd_splat_cells.comp — splat step 3: final split of each leaf to one survivor
// per cell and splatting of Eq. 10 into the tree's fixed-point sub-image (paper
// §6, §6.2; DESIGN.md reconstruction 1–3). C++ twin: cpu_reference/kdtree/kd_splat.cpp
// (kdSplatTree); test: tests/kd_kernels_test.cpp.
// Invocation n = one node slot of the wave: the root records the exponent (and
// splats an empty tree's core with 0); a leaf with survivors splats its cells.
// simg sums and the dropped count use int64/uint atomicAdd: exact and
// commutative, no float accumulation across invocations, so the sub-images do
// not depend on scheduling. The host gathers them in subspace order
// (sampler/kdtree_sampler.cpp), the same code for both paths.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_push.glsl"
#include "kdtree/tree_nodes.h"
#include "kdtree/splat.h"

void main() {
    uint n = kdInvocation();
    if (n == KD_NONE) return;
    uint t = kdTreeOf(n, KT_NODE_BASE);
    if (n - tree[t * KD_TREE_U + KT_NODE_BASE] < tree[t * KD_TREE_U + KT_NODE_COUNT]) kdSplatNode(t, n);
    kdCheckLoopLimit(t, KD_K_SPLAT_CELLS);
}
