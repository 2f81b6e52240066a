// budget.h — stage-1 sizing (Eq. 1) and the per-subspace budgets (Eq. 9 as
// generalised by DESIGN.md §3 stage 1.1 and 1.3). Host C++, deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace kdar::sampler {

struct InitialSizing {
    uint64_t NT = 0;      // W·H·spp
    double Mc = 0;        // samples that fit the memory budget
    uint64_t NDelta = 0;  // ω·NT·D/Mc + 1 (Eq. 1), floored
    uint64_t NI = 0;      // max(NDelta·UΩ, (1 % + 4 %·ω)·NT) clamped to [1 %, 5 %] of NT, then
                          // to <= Mc and <= kMaxStage1Samples; >= 1, <= NT
};
// Stage 1's one tree indexes samples with 32 bits (and nodes with about twice that many).
constexpr uint64_t kMaxStage1Samples = uint64_t(1) << 30;
InitialSizing initialSizing(uint64_t NT, int D, double omega, std::size_t memBytes, int u0,
                            std::size_t bytesPerSample);

// Bi = max(0, εi/Σε · NT − ni), scaled to sum to NT − Σni and rounded by largest
// remainder (ties: lower index), so ΣBi = NT − Σni exactly and Bi >= 0.
// Σε = 0 (or non-finite errors) spreads NT by volume instead. err, vol >= 0.
std::vector<uint64_t> computeBudgets(const std::vector<double>& err, const std::vector<double>& vol,
                                     const std::vector<uint64_t>& n, uint64_t NT);

// total split in proportion to weights (>= 0; all 0: evenly) by largest
// remainder (ties: lower index): the parts sum to total exactly.
std::vector<uint64_t> largestRemainder(const std::vector<double>& weights, uint64_t total);

// Budgets raised to at least minimum[i] each, the same total: the raise comes
// from the others' parts above their minimum, in proportion. When the minima
// exceed the total, the total is split in proportion to them.
std::vector<uint64_t> applyMinimum(const std::vector<uint64_t>& B, const std::vector<uint64_t>& minimum);

}  // namespace kdar::sampler
