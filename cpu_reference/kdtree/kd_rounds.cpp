// kd_rounds.cpp — CPU twin of the round kernels shaders/kd_select.comp,
// kd_throw.comp, kd_trace.comp and kd_insert.comp (paper §4, §5; DESIGN.md §3
// stage 2.2–2.3), and of kd_throw_one.comp and kd_insert_direct.comp, the
// GPU's kernels for the one-try and direct-dart paths of the same functions
// (kdThrowDart, kdInsertDart take them here). Tests:
// tests/sampler_kdtree_test.cpp, tests/kd_kernels_test.cpp.
//
// The trees of a wave are independent (each round of tree t reads and writes only
// tree t's ranges, and an evaluation depends only on its point), so the CPU runs
// every tree's rounds to completion in one task: select → throw its K slots →
// evaluate its darts in slot order → insert, until it selects nothing;
// then (stage 2) the pass that opens the next generation (kd_generation.cpp),
// until the budget is spent.
// The buffers end bit-identical to the GPU's lock-step rounds (one select, throw,
// trace and insert dispatch per round over all trees; a finished tree's extra
// rounds change nothing), without four barriers per round.
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/parallel.h"

#include <algorithm>

namespace kdar::kd {

RoundStats roundStats(const Wave& w) {
    RoundStats st;
    const uint32_t T = w.treeCount();
    for (uint32_t t = 0; t < T; ++t) {
        st.rounds = std::max<uint64_t>(st.rounds, w.field(t, KT_ROUNDS));
        st.darts += w.field(t, KT_DART_COUNTER);
    }
    // A tree whose heap ran dry after n_t rounds stalls in lock-step iterations
    // n_t .. R (R = rounds; the last iteration throws nothing).
    for (uint32_t t = 0; t < T; ++t)
        if (w.field(t, KT_OWN_DONE) < w.field(t, KT_BUDGET)) st.stalled += st.rounds - w.field(t, KT_ROUNDS) + 1;
    return st;
}

RoundStats runRounds(Wave& w, const EvalFn& eval) {
    Kernels k = w.kernels();
    const uint32_t T = w.treeCount(), K = w.params.ip.w, D = w.params.ip.x, G = w.params.ir.w;
    std::vector<uint32_t> order(T);  // largest budgets first: better load balance only
    for (uint32_t t = 0; t < T; ++t) order[t] = t;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return w.field(a, KT_BUDGET) > w.field(b, KT_BUDGET);
    });
    parallelFor(T, [&](size_t b, size_t e) {
        std::vector<float> points(size_t(K) * D), out(size_t(K) * 8);
        std::vector<uint32_t> slotOf(K);
        for (size_t i = b; i < e; ++i) {
            const uint32_t t = order[i];
            for (;;) {  // generations (stage 1: one)
                for (;;) {
                    k.kdSelect(t);
                    for (uint32_t j = t * K; j < (t + 1) * K; ++j) k.kdThrowDart(j);
                    const uint32_t rd = w.field(t, KT_ROUND_DARTS);
                    if (rd == 0) break;
                    size_t n = 0;
                    for (uint32_t j = t * K; j < t * K + rd; ++j) {
                        for (uint32_t d = 0; d < D; ++d) points[n * D + d] = w.dpos[size_t(j) * KD_MAXD + d];
                        slotOf[n++] = j;
                    }
                    if (n > 0) eval(points.data(), n, out.data());
                    for (size_t q = 0; q < n; ++q) {
                        const uint32_t j = slotOf[q];
                        // As kd_trace.comp stores them: no denormal enters a buffer.
                        for (int c = 0; c < 3; ++c) w.dval[size_t(j) * 4 + c] = kdFlushDenormal(out[q * 8 + c]);
                        for (int c = 0; c < 3; ++c) w.daux[size_t(j) * 4 + c] = kdFlushDenormal(out[q * 8 + 3 + c]);
                    }
                    k.kdInsertRound(t);
                }
                // Stage 1 has one generation; stage 2 opens the next until the budget is spent.
                if (G == 0 || w.field(t, KT_OWN_DONE) >= w.field(t, KT_BUDGET)) break;
                generationPass(w, t);
                if (w.field(t, KT_GEN_SIZE) == 0) break;
            }
        }
    }, 1);
    return roundStats(w);
}

}  // namespace kdar::kd
