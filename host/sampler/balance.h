// balance.h — which worker runs which subspaces in a distributed render: the
// longest-processing-time-first rule (Graham 1969: within 4/3 of the best
// makespan). Subspaces by cost, largest first, each onto the worker whose load
// after it, in that worker's own seconds per unit of cost, is least; ties to
// the lower worker. Deterministic: every worker computes the same shares.
#pragma once

#include <cstdint>
#include <vector>

namespace kdar::sampler {

// cost[i]: subspace i's work (its samples: stage-1 ones it starts from plus its
// budget). secondsPerCost[w]: worker w's measured speed (empty: all equal).
// Returns per worker its subspace ids, ascending.
std::vector<std::vector<uint32_t>> balanceSubspaces(const std::vector<double>& cost, int workers,
                                                    const std::vector<double>& secondsPerCost = {});

// max over workers of its load divided by the mean load (1 = perfect).
double loadImbalance(const std::vector<double>& loads);

}  // namespace kdar::sampler
