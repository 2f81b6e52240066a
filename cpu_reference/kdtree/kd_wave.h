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

#include "cpu_reference/huge_page_allocator.h"
#include "cpu_reference/kdtree/kernels.h"

namespace kdar::kd {

struct TreeSpec {
    uint32_t subspace = 0;   // RNG stream
    uint32_t budget = 0;     // Bi: new own samples to evaluate
    uint32_t sampleCap = 0;  // initial + budget + K
    uint32_t nodeCap = 0;
    float rootLo[8] = {}, rootHi[8] = {};  // extended box
    float coreLo[8] = {}, coreHi[8] = {};  // the subspace
    uint32_t px0 = 0, py0 = 0, pw = 0, ph = 0;  // sub-image (pixels)
};

// Nodes a tree of `samples` samples may need: every split needs a leaf over
// `split` samples and gives both children at least (split+1)/2 (kdSplit refuses
// a split that would exceed the capacity, so the bound is a sizing, not a proof).
uint32_t nodeCapacity(uint32_t samples, uint32_t split);
// Element counts of a wave's arrays (or of one tree's share): the planner keeps
// every array of a wave within the device's largest binding.
struct WaveCounts {
    std::size_t trees = 0, samples = 0, nodes = 0, pixels = 0;
    WaveCounts operator+(const WaveCounts& o) const {
        return {trees + o.trees, samples + o.samples, nodes + o.nodes, pixels + o.pixels};
    }
};
WaveCounts countsOf(const TreeSpec& spec);
// Bytes of the largest array of a wave with these counts (K dart slots per tree).
std::size_t largestBufferBytes(const WaveCounts& c, uint32_t K);
// Bytes this module allocates for one tree (anisotropy: the Poisson tries' node vectors).
std::size_t treeBytes(uint32_t sampleCap, uint32_t nodeCap, uint32_t K, std::size_t pixels, bool anisotropy);

// Evaluates count points (D floats each) into out (8 floats each: r, g, b,
// depth, velocity x, velocity y, 0, 0). Called once per round: the trace dispatch.
// motion = false: the velocity may be left 0 (dartsReadMotion).
using EvalFn = std::function<void(const float* points, std::size_t count, float* out, bool motion)>;

// Whether a wave's kernels read its darts' screen velocity: stage 1 and stored
// stage-2 samples do (the leaf error's F_mot, tree_nodes.h); darts that go
// straight to their pixels (KD_FLAG_DIRECT, insert.h) unkept do not, so their
// evaluation skips it, on both devices (kd_trace.comp's KD_TRACE_NO_MOTION):
// their values, hashes and images are the same bits either way.
inline bool dartsReadMotion(const KdParams& p) {
    return !(p.ir.w != 0u && (p.iq.w & KD_FLAG_DIRECT) != 0u && (p.iq.w & KD_FLAG_DIRECT_KEEP) == 0u);
}

class Wave;

// Watches the CPU reference's loops without changing them (the accuracy shadow,
// host/sampler/accuracy_shadow.h): generationPass calls it for tree t right before
// and right after the pass that opens the next generation (generation.h), while
// the buffers still hold the finished generation's plan (before) and the new
// plan with the errors it was made from (after). Called from worker threads,
// one tree per call, so an observer must be thread-safe; it only reads.
class WaveObserver {
public:
    virtual ~WaveObserver() = default;
    virtual void beforeGenerationPass(const Wave& w, uint32_t t) = 0;
    virtual void afterGenerationPass(const Wave& w, uint32_t t) = 0;
};

// One array of a wave, as the kernels see it (binding = KD_B_* of kdtree_abi.h).
enum class ElemType { F32, U32 };
struct WaveArray {
    const char* name;   // the kernels' name: "spos", "nlink", ...
    uint32_t binding;
    ElemType type;
    uint32_t stride;    // elements per record (sample, node, tree, slot, pixel)
    void* data;
    std::size_t count;  // elements
    std::size_t bytes() const { return count * 4; }
};

// The arrays of a wave: large, written from the start (HugePageAllocator).
template <class T>
using WaveVector = std::vector<T, HugePageAllocator<T>>;

class Wave {
public:
    KdParams params{};
    std::vector<TreeSpec> specs;
    WaveVector<float> spos, sval, saux, nlo, nhi, naniso, nstat, heapKey, treeF, dpos, dval, daux;
    WaveVector<uint32_t> sflag, snext, sout, nlink, heapNode, tree, ddat, simg, sspp, nplan;
    // Not part of the kernels' state: null unless an observer watches the CPU loops.
    WaveObserver* observer = nullptr;

    // Allocates all buffers for these trees (K dart slots each).
    void allocate(const KdParams& p, const std::vector<TreeSpec>& trees);
    // Appends an initial sample to tree t (before build); returns its index.
    uint32_t addSample(uint32_t t, const float* pos, uint32_t flags);
    Kernels kernels();
    // All KD_BINDINGS arrays in binding order (for device copies and comparisons).
    std::vector<WaveArray> arrays();
    std::size_t bytes() const;
    uint32_t treeCount() const { return uint32_t(specs.size()); }
    uint32_t field(uint32_t t, uint32_t f) const { return tree[t * KD_TREE_U + f]; }
};

struct RoundStats {
    uint64_t rounds = 0;
    uint64_t darts = 0;
    uint64_t stalled = 0;  // trees whose heap ran dry before the budget (0 by the fake rule)
};

// kd_build.cpp: the initial trees, then (stage 2, P.ir.w = G > 0) the plan of
// generation 1, else (stage 1) the heap.
void buildAll(Wave& w);
// kd_generation.cpp: open the next generation of tree t (generation.h).
void generationPass(Wave& w, uint32_t t);
RoundStats runRounds(Wave& w, const EvalFn& eval);  // kd_rounds.cpp
// The statistics of finished rounds, from the descriptors (KT_ROUNDS, dart
// counters, budgets): the same for the CPU's tree-by-tree and the GPU's lock-step
// loop. rounds = the largest per-tree count; stalled as in runRounds.
RoundStats roundStats(const Wave& w);
void noiseAll(Wave& w);  // kd_noise.cpp
void splatAll(Wave& w);  // kd_splat.cpp

}  // namespace kdar::kd
