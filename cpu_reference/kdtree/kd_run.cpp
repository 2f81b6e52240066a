// kd_run.cpp — the CPU loops over the kd-tree kernels (paper §4–§6; DESIGN.md §3).
//
// Invocation mapping per loop: build, select+throw, insert, splat: one tree;
// throw: one dart slot (run inside its tree's task); noise: one sample. Each
// invocation writes only its own ranges (see the kernel headers), so the
// parallelFor chunking cannot change a bit. A round's evaluations are one call
// of the evaluator over the darts compacted in slot order (the trace dispatch).
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/parallel.h"

namespace kdar::kd {

void buildAll(Wave& w) {
    Kernels k = w.kernels();
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) k.kdBuild(uint32_t(t));
    }, 1);
}

RoundStats runRounds(Wave& w, const EvalFn& eval) {
    Kernels k = w.kernels();
    const uint32_t T = w.treeCount(), K = w.params.ip.w, D = w.params.ip.x;
    RoundStats st;
    std::vector<float> points(size_t(T) * K * D), out(size_t(T) * K * 8);
    std::vector<uint32_t> slotOf(size_t(T) * K);
    for (;;) {
        parallelFor(T, [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t) {
                k.kdSelect(uint32_t(t));
                for (uint32_t j = uint32_t(t) * K; j < uint32_t(t + 1) * K; ++j) k.kdThrowDart(j);
            }
        }, 1);
        uint64_t darts = 0;
        size_t n = 0;
        for (uint32_t t = 0; t < T; ++t) {
            uint32_t rd = w.field(t, KT_ROUND_DARTS);
            darts += rd;
            if (rd == 0 && w.field(t, KT_OWN_DONE) < w.field(t, KT_BUDGET)) st.stalled++;
            for (uint32_t j = t * K; j < t * K + rd; ++j) {
                if (w.ddat[j * 4 + 1] & KD_D_FAKE) continue;
                for (uint32_t d = 0; d < D; ++d) points[n * D + d] = w.dpos[size_t(j) * KD_MAXD + d];
                slotOf[n++] = j;
            }
        }
        if (darts == 0) break;
        if (n > 0) eval(points.data(), n, out.data());
        for (size_t i = 0; i < n; ++i) {
            uint32_t j = slotOf[i];
            for (int c = 0; c < 3; ++c) w.dval[size_t(j) * 4 + c] = out[i * 8 + c];
            for (int c = 0; c < 3; ++c) w.daux[size_t(j) * 4 + c] = out[i * 8 + 3 + c];
        }
        parallelFor(T, [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t) k.kdInsertRound(uint32_t(t));
        }, 1);
        st.rounds++;
        st.darts += darts;
        if (st.stalled > 0) {  // a dry heap cannot refill: stop those trees, keep the rest going
            bool any = false;
            for (uint32_t t = 0; t < T; ++t)
                any = any || (w.field(t, KT_ROUND_DARTS) > 0);
            if (!any) break;
        }
    }
    return st;
}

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

void splatAll(Wave& w) {
    Kernels k = w.kernels();
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) k.kdSplatTree(uint32_t(t));
    }, 1);
}

}  // namespace kdar::kd
