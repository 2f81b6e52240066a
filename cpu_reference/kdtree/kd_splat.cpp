// kd_splat.cpp — CPU twin of shaders/kd_splat_{samples,leaves,cells}.comp: final split and splatting into
// per-tree int64 sub-images (paper §6, §6.2; DESIGN.md reconstruction 1–3).
// Test: tests/kd_kernels_test.cpp.
// Invocation t = one tree (kdSplatTree runs the three GPU steps in order): it writes only tree t's sub-image and
// descriptor; sums are integers, so the chunking cannot change a bit.
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/parallel.h"

namespace kdar::kd {

void splatAll(Wave& w) {
    Kernels k = w.kernels();
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) k.kdSplatTree(uint32_t(t));
    }, 1);
}

}  // namespace kdar::kd
