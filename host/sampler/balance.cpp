// balance.cpp — balanceSubspaces (balance.h).
#include "sampler/balance.h"

#include <algorithm>
#include <numeric>

#include "kdar/error.h"

namespace kdar::sampler {

std::vector<std::vector<uint32_t>> balanceSubspaces(const std::vector<double>& cost, int workers,
                                                    const std::vector<double>& secondsPerCost) {
    if (workers < 1) throw Error("balanceSubspaces: at least one worker");
    if (!secondsPerCost.empty() && secondsPerCost.size() != size_t(workers))
        throw Error("balanceSubspaces: one speed per worker");
    std::vector<uint32_t> order(cost.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return cost[a] > cost[b]; });
    std::vector<double> load(size_t(workers), 0.0);
    auto shares = std::vector<std::vector<uint32_t>>(size_t(workers));
    for (uint32_t id : order) {
        int best = 0;
        double bestAfter = 0.0;
        for (int w = 0; w < workers; ++w) {
            const double rate = secondsPerCost.empty() ? 1.0 : secondsPerCost[size_t(w)];
            const double after = load[size_t(w)] + cost[id] * rate;
            if (w == 0 || after < bestAfter) best = w, bestAfter = after;
        }
        load[size_t(best)] = bestAfter;
        shares[size_t(best)].push_back(id);
    }
    for (auto& s : shares) std::sort(s.begin(), s.end());
    return shares;
}

double loadImbalance(const std::vector<double>& loads) {
    if (loads.empty()) return 1.0;
    const double mean = std::accumulate(loads.begin(), loads.end(), 0.0) / double(loads.size());
    const double mx = *std::max_element(loads.begin(), loads.end());
    return mean > 0.0 ? mx / mean : 1.0;
}

}  // namespace kdar::sampler
