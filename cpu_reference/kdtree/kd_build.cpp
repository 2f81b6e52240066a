// kd_build.cpp — the initial kd-tree of every tree of a wave (paper §4, §5;
// DESIGN.md §3 stage 2.1). Part of initialization: it runs on the CPU for both
// paths (VulkanWaveBackend uploads the built wave; one GPU invocation per tree
// would loop over all of a subspace's stage-1 samples, past lavapipe's loop
// limit). Then each stage-2 tree plans its first generation (generation.h),
// stage 1's tree builds its heap.
// Test: tests/kdtree_tree_test.cpp.
// Invocation t = one tree (kdBuild): it writes only tree t's ranges, so the
// parallelFor chunking cannot change a bit.
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/parallel.h"

namespace kdar::kd {

void buildAll(Wave& w) {
    Kernels k = w.kernels();
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) {
            k.kdBuild(uint32_t(t));
            if (w.params.ir.w > 0) generationPass(w, uint32_t(t));  // plans generation 1
            else k.kdBuildHeap(uint32_t(t));
        }
    }, 1);
}

}  // namespace kdar::kd
