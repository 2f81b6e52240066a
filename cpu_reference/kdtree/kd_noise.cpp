// kd_noise.cpp — CPU twin of shaders/kd_noise.comp: kNN noise removal (paper §6.1;
// DESIGN.md reconstruction 2). Test: tests/kd_kernels_test.cpp.
// Invocation = one sample slot of a tree (kdNoise): it writes only sout[s], so
// the chunking cannot change a bit. Slots past a tree's sample count are left as
// allocated (0), as the shader leaves them.
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/parallel.h"

namespace kdar::kd {

void noiseAll(Wave& w) {
    Kernels k = w.kernels();
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) {
            uint32_t sb = w.field(uint32_t(t), KT_SAMPLE_BASE);
            uint32_t se = sb + w.field(uint32_t(t), KT_SAMPLE_COUNT);
            for (uint32_t s = sb; s < se; ++s) k.kdNoise(uint32_t(t), s);
        }
    }, 1);
}

}  // namespace kdar::kd
