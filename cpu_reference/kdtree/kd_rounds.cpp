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
#include <functional>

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

// Slots a worker takes at once when a round is split (a few hundred µs of tracing).
constexpr uint32_t kSlotGrain = 128;

RoundStats runRounds(Wave& w, const EvalFn& eval) {
    Kernels k = w.kernels();
    const uint32_t T = w.treeCount(), K = w.params.ip.w, D = w.params.ip.x, G = w.params.ir.w;
    std::vector<uint32_t> order(T);  // largest budgets first: better load balance only
    for (uint32_t t = 0; t < T; ++t) order[t] = t;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return w.field(a, KT_BUDGET) > w.field(b, KT_BUDGET);
    });
    // Fewer trees than twice the workers (a small image, a few large subspaces):
    // one tree's rounds would leave workers idle (measured: 2 trees of 46k and 30k
    // darts on 2 cores), so each round's slots are split too. Either way every slot
    // is thrown and evaluated exactly as alone: the same bits.
    const bool nested = T < 2u * uint32_t(workerCount());
    const bool motion = dartsReadMotion(w.params);
    auto forSlots = [nested](uint32_t n, const std::function<void(uint32_t, uint32_t)>& body) {
        if (!nested || n <= kSlotGrain) {
            if (n > 0) body(0, n);
            return;
        }
        parallelFor(n, [&](size_t b, size_t e) { body(uint32_t(b), uint32_t(e)); }, kSlotGrain);
    };
    parallelFor(T, [&](size_t b, size_t e) {
        std::vector<float> points(size_t(K) * D), out(size_t(K) * 8);
        for (size_t i = b; i < e; ++i) {
            const uint32_t t = order[i];
            for (;;) {  // generations (stage 1: one)
                for (;;) {
                    k.kdSelect(t);
                    // Slots of one round are independent (dart.h, kd_trace.comp): with
                    // fewer trees than workers they are spread over the workers too.
                    forSlots(K, [&](uint32_t b, uint32_t e) {
                        for (uint32_t j = t * K + b; j < t * K + e; ++j) k.kdThrowDart(j);
                    });
                    const uint32_t rd = w.field(t, KT_ROUND_DARTS);
                    if (rd == 0) break;
                    forSlots(rd, [&](uint32_t b, uint32_t e) {
                        for (uint32_t q = b; q < e; ++q) {
                            const size_t j = size_t(t) * K + q;
                            for (uint32_t d = 0; d < D; ++d) points[size_t(q) * D + d] = w.dpos[j * KD_MAXD + d];
                        }
                        eval(points.data() + size_t(b) * D, e - b, out.data() + size_t(b) * 8, motion);
                        for (uint32_t q = b; q < e; ++q) {
                            const size_t j = size_t(t) * K + q;
                            // As kd_trace.comp stores them: no denormal enters a buffer.
                            for (int c = 0; c < 3; ++c) w.dval[j * 4 + c] = kdFlushDenormal(out[size_t(q) * 8 + c]);
                            for (int c = 0; c < 3; ++c) w.daux[j * 4 + c] = kdFlushDenormal(out[size_t(q) * 8 + 3 + c]);
                        }
                    });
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
