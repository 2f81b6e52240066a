// kd_wave.h — the flat buffers of one wave of kd-trees and the CPU loops that
// run the kernels of shaders/kdtree/ over them (paper §4–§6, DESIGN.md §3–§5).
//
// A wave is a set of trees (stage 1: one tree over [0,1)^D; stage 2: the
// subspaces resident at once). Capacities come from the specs: allocate by
// count → prefix sum → scatter; nothing grows later. The loops run one kernel
// invocation per tree / dart slot / sample with parallelFor; every invocation
// writes disjoint ranges, so results are the same for any thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "cpu_reference/kdtree/kernels.h"

namespace kdar::kd {

struct TreeSpec {
    uint32_t subspace = 0;   // RNG stream
    uint32_t budget = 0;     // Bi: new own samples to evaluate
    uint32_t fakeCap = 0;
    uint32_t sampleCap = 0;  // initial + budget + fakeCap + K
    uint32_t nodeCap = 0;
    float rootLo[8] = {}, rootHi[8] = {};  // extended box
    float coreLo[8] = {}, coreHi[8] = {};  // the subspace
    uint32_t px0 = 0, py0 = 0, pw = 0, ph = 0;  // sub-image (pixels)
};

// Nodes a tree of `samples` samples may need: every split needs a leaf over
// `split` samples and gives both children at least (split+1)/2 (kdSplit refuses
// a split that would exceed the capacity, so the bound is a sizing, not a proof).
uint32_t nodeCapacity(uint32_t samples, uint32_t split);
// Bytes this module allocates for one tree.
std::size_t treeBytes(uint32_t sampleCap, uint32_t nodeCap, uint32_t K, std::size_t pixels);

// Evaluates count points (D floats each) into out (8 floats each: r, g, b,
// depth, velocity x, velocity y, 0, 0). Called once per round: the trace dispatch.
using EvalFn = std::function<void(const float* points, std::size_t count, float* out)>;

class Wave {
public:
    KdParams params{};
    std::vector<TreeSpec> specs;
    std::vector<float> spos, sval, saux, nlo, nhi, naniso, nstat, heapKey, treeF, dpos, dval, daux;
    std::vector<uint32_t> sflag, snext, sout, nlink, heapNode, tree, ddat, sspp;
    std::vector<int64_t> simg;

    // Allocates all buffers for these trees (K dart slots each).
    void allocate(const KdParams& p, const std::vector<TreeSpec>& trees);
    // Appends an initial sample to tree t (before build); returns its index.
    uint32_t addSample(uint32_t t, const float* pos, uint32_t flags);
    Kernels kernels();
    std::size_t bytes() const;
    uint32_t treeCount() const { return uint32_t(specs.size()); }
    uint32_t field(uint32_t t, uint32_t f) const { return tree[t * KD_TREE_U + f]; }
};

struct RoundStats {
    uint64_t rounds = 0;
    uint64_t darts = 0;
    uint64_t stalled = 0;  // trees whose heap ran dry before the budget (0 by the fake rule)
};

void buildAll(Wave& w);
RoundStats runRounds(Wave& w, const EvalFn& eval);
void noiseAll(Wave& w);
void splatAll(Wave& w);

}  // namespace kdar::kd
