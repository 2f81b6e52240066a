// mdas_tree.h — the one kd-tree of multidimensional adaptive sampling
// (Hachisuka et al., "Multidimensional Adaptive Sampling and Reconstruction
// for Ray Tracing", SIGGRAPH 2008) over the whole render space: the mdas
// baseline's data structure (docs/baselines.md, "mdas").
//
// Every leaf holds at most `capacity` samples. A sample goes to the leaf that
// contains it; a leaf that would then hold capacity + 1 splits at the median
// of its samples along its longest scaled side (the midpoint between the two
// middle coordinates), so both children keep samples and every leaf but an
// empty root holds at least one. Boxes are kept per node in [0,1) units; the
// scale (x spans s·W, y s·H, the rest 1, DESIGN §2) weighs sides, volumes and
// distances.
//
// Host C++ only: mdas runs sequentially on the CPU, as the paper did (its
// samples are traced in parallel by the integrand).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace kdar::mdas {

constexpr int kMaxDims = 7;
constexpr int kMaxCapacity = 8;
constexpr uint32_t kNone = UINT32_MAX;

struct Node {
    uint32_t left = kNone;   // children left, left + 1; kNone for a leaf
    float plane = 0.0f;      // split coordinate (left: p[dim] < plane)
    uint8_t dim = 0;
    uint8_t count = 0;       // samples of a leaf
    std::array<uint32_t, kMaxCapacity> samples{};
    bool leaf() const { return left == kNone; }
};

class Tree {
public:
    // D dimensions, scale[d] the scaled length of dimension d's [0,1) side.
    Tree(int D, const float* scale, int capacity);

    int D() const { return D_; }
    int capacity() const { return capacity_; }
    std::size_t samples() const { return points_.size() / size_t(D_); }
    const float* point(uint32_t i) const { return &points_[size_t(i) * D_]; }
    const std::vector<Node>& nodes() const { return nodes_; }
    const float* lo(uint32_t node) const { return &box_[size_t(node) * 2 * D_]; }
    const float* hi(uint32_t node) const { return &box_[size_t(node) * 2 * D_ + D_]; }

    // The leaf whose box contains p.
    uint32_t leafOf(const float* p) const;
    // Adds sample p (its index is samples() before the call) to its leaf,
    // splitting the leaf when full. Returns the leaf that now holds it; `split`
    // (if given) receives the split node or kNone.
    uint32_t insert(const float* p, uint32_t* split = nullptr);
    // Builds an empty tree from n samples at once (their indices 0..n−1) by the
    // same median rule, top down: balanced, where inserting samples in image
    // order would grow a chain of splits along the first row.
    void build(const float* points, std::size_t n);

    // Scaled volume of a node's box; squared scaled distance of two points.
    double volume(uint32_t node) const;
    float distance2(const float* a, const float* b) const;

    // Room for n samples in all, and for the nodes they are measured to need
    // (0.82 per sample on the bundled scenes; kNodesPerSample leaves a margin).
    static constexpr double kNodesPerSample = 0.9;
    void reserve(std::size_t n);
    // Bytes that n samples are expected to hold (the reserve above, the values
    // and the heap): what the sampler checks against --mem before it starts.
    static double bytesFor(std::size_t n, int D);
    // Bytes held: points, nodes, boxes (for the sampler's memory stat).
    std::size_t bytes() const;

    // Throws kdar::Error naming the first broken invariant: every sample in
    // exactly one leaf and inside its box, leaf counts within capacity and
    // nonzero (but for an empty root), children tiling their parent at the plane.
    void validate() const;

private:
    void split(uint32_t leaf);
    // The split of `node` for the samples [begin, end) (reordered): the median
    // along its longest scaled side that separates them; false if none does.
    bool choosePlane(uint32_t node, uint32_t* begin, uint32_t* end, int& dim, float& plane) const;
    uint32_t makeChildren(uint32_t node, int dim, float plane);  // returns the left child

    int D_, capacity_;
    std::array<float, kMaxDims> scale_{};
    std::vector<float> points_;  // D per sample
    std::vector<Node> nodes_;
    std::vector<float> box_;     // 2·D per node: lo then hi
};

}  // namespace kdar::mdas
