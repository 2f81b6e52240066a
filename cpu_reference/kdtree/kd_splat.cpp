// kd_splat.cpp — CPU twin of shaders/kd_splat_{samples,leaves,pixels}.comp: the
// reconstruction of every tree into its sub-image (paper §6, §6.2; DESIGN.md
// reconstruction; shaders/kdtree/splat.h). Tests: tests/kd_kernels_test.cpp,
// tests/kd_accum_test.cpp, tests/sampler_truth_test.cpp.
// Steps 1–2 run per tree (one task owns a tree's counters, as the atomics on the
// GPU leave them); step 3 runs per sub-image pixel, each writing only its own
// record, so the chunking cannot change a bit.
#include <algorithm>

#include "cpu_reference/kdtree/kd_wave.h"
#include "cpu_reference/parallel.h"

namespace kdar::kd {

void splatAll(Wave& w) {
    Kernels k = w.kernels();
    // As the GPU: the whole heapNode buffer zeroed (node slots and, steered, the
    // plan's per-pixel counts: generation.h), then the survivor counts.
    std::fill(w.heapNode.begin(), w.heapNode.end(), 0u);
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t ti = b; ti < e; ++ti) {
            const uint32_t t = uint32_t(ti);
            const uint32_t base = w.field(t, KT_NODE_BASE), sb = w.field(t, KT_SAMPLE_BASE);
            for (uint32_t s = sb; s < sb + w.field(t, KT_SAMPLE_COUNT); ++s) k.kdSplatSample(t, s);
            for (uint32_t n = base; n < base + w.field(t, KT_NODE_COUNT); ++n) k.kdSplatLeafCount(t, n);
        }
    }, 1);
    const size_t pixels = w.sspp.size();
    parallelFor(pixels, [&](size_t b, size_t e) {
        uint32_t t = 0;
        for (size_t i = b; i < e; ++i) {
            while (t + 1 < w.treeCount() && w.field(t + 1, KT_IMG_BASE) <= i) ++t;
            k.kdSplatPixel(t, uint32_t(i - w.field(t, KT_IMG_BASE)));
        }
    }, 16);
}

}  // namespace kdar::kd
