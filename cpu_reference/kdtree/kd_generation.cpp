// kd_generation.cpp — CPU twin of shaders/kd_gen_error.comp and kd_gen_plan.comp:
// the pass that opens a generation of stage-2 darts (errors with the previous
// generations visible, then the plan of strata; shaders/kdtree/generation.h;
// steered, the errors are the pixels' own: steer.h).
// Tests: tests/kd_kernels_test.cpp, tests/sampler_truth_test.cpp.
// One call runs both GPU steps over one tree in order; a tree's pass reads and
// writes only that tree's ranges, so running trees one by one (kd_rounds.cpp,
// kd_build.cpp) gives the bits of the GPU's wave-wide dispatches. An observer
// (the accuracy shadow, Wave::observer) only reads the buffers around the pass.
#include "cpu_reference/kdtree/kd_wave.h"

namespace kdar::kd {

void generationPass(Wave& w, uint32_t t) {
    if (w.observer) w.observer->beforeGenerationPass(w, t);
    Kernels k = w.kernels();
    if (k.kdSteered()) {  // the strata are the tree's pixels (steer.h)
        const uint32_t pixels = w.field(t, KT_PW) * w.field(t, KT_PH);
        for (uint32_t r = 0; r < pixels; ++r) k.kdGenPixelError(t, r);
    } else {
        const uint32_t base = w.field(t, KT_NODE_BASE), end = base + w.field(t, KT_NODE_COUNT);
        for (uint32_t n = base; n < end; ++n) k.kdGenLeafError(t, n);
    }
    k.kdGenPlan(t);
    if (w.observer) w.observer->afterGenerationPass(w, t);
}

}  // namespace kdar::kd
