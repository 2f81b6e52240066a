// kd_run.cpp — the CPU loops over the kd-tree kernels (paper §4–§6; DESIGN.md §3).
//
// Invocation mapping per loop: build, select+throw, insert, splat: one tree;
// throw: one dart slot (run inside its tree's task); noise: one sample. Each
// invocation writes only its own ranges (see the kernel headers), so the
// parallelFor chunking cannot change a bit. The rounds run tree by tree (see
// runRounds): a tree's round evaluates its non-fake darts in slot order,
// bit-identical to the GPU's one trace dispatch per round over all trees.
#include "cpu_reference/kdtree/kd_wave.h"

#include "cpu_reference/parallel.h"

#include <algorithm>

namespace kdar::kd {

void buildAll(Wave& w) {
    Kernels k = w.kernels();
    parallelFor(w.treeCount(), [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) k.kdBuild(uint32_t(t));
    }, 1);
}

// The trees of a wave are independent (each round of tree t reads and writes only
// tree t's ranges, and an evaluation depends only on its point), so the CPU runs
// every tree's rounds to completion in one task: select+throw → evaluate its
// non-fake darts in slot order → insert, until it throws no dart. The buffers end
// bit-identical to the lock-step rounds of the GPU mapping (one select, trace and
// insert dispatch per round over all trees), without three barriers per round.
// Statistics are those of the lock-step loop: rounds = the largest per-tree count;
// a tree whose heap ran dry after n_t rounds is counted as stalled in each of the
// lock-step iterations n_t .. R (R = rounds, the last iteration throws nothing).
RoundStats runRounds(Wave& w, const EvalFn& eval) {
    Kernels k = w.kernels();
    const uint32_t T = w.treeCount(), K = w.params.ip.w, D = w.params.ip.x;
    std::vector<uint64_t> nRounds(T, 0), nDarts(T, 0);
    std::vector<uint8_t> dry(T, 0);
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
            for (;;) {
                k.kdSelect(t);
                for (uint32_t j = t * K; j < (t + 1) * K; ++j) k.kdThrowDart(j);
                const uint32_t rd = w.field(t, KT_ROUND_DARTS);
                if (rd == 0) {
                    dry[t] = w.field(t, KT_OWN_DONE) < w.field(t, KT_BUDGET) ? 1 : 0;
                    break;
                }
                size_t n = 0;
                for (uint32_t j = t * K; j < t * K + rd; ++j) {
                    if (w.ddat[j * 4 + 1] & KD_D_FAKE) continue;
                    for (uint32_t d = 0; d < D; ++d) points[n * D + d] = w.dpos[size_t(j) * KD_MAXD + d];
                    slotOf[n++] = j;
                }
                if (n > 0) eval(points.data(), n, out.data());
                for (size_t q = 0; q < n; ++q) {
                    const uint32_t j = slotOf[q];
                    for (int c = 0; c < 3; ++c) w.dval[size_t(j) * 4 + c] = out[q * 8 + c];
                    for (int c = 0; c < 3; ++c) w.daux[size_t(j) * 4 + c] = out[q * 8 + 3 + c];
                }
                k.kdInsertRound(t);
                nRounds[t]++;
                nDarts[t] += rd;
            }
        }
    }, 1);
    RoundStats st;
    for (uint32_t t = 0; t < T; ++t) {
        st.rounds = std::max(st.rounds, nRounds[t]);
        st.darts += nDarts[t];
    }
    for (uint32_t t = 0; t < T; ++t)
        if (dry[t]) st.stalled += st.rounds - nRounds[t] + 1;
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
