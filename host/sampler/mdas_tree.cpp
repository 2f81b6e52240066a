// mdas_tree.cpp — see mdas_tree.h.
#include "sampler/mdas_tree.h"

#include <algorithm>
#include <string>

#include "kdar/error.h"

namespace kdar::mdas {

Tree::Tree(int D, const float* scale, int capacity) : D_(D), capacity_(capacity) {
    if (D < 1 || D > kMaxDims) throw Error("mdas: 1..7 dimensions");
    if (capacity < 1 || capacity >= kMaxCapacity) throw Error("mdas: leaf capacity must be in 1..7");
    for (int d = 0; d < D; ++d) scale_[d] = scale[d];
    nodes_.emplace_back();
    box_.assign(size_t(2) * D, 0.0f);
    for (int d = 0; d < D; ++d) box_[D + d] = 1.0f;
}

uint32_t Tree::leafOf(const float* p) const {
    uint32_t n = 0;
    while (!nodes_[n].leaf()) n = nodes_[n].left + (p[nodes_[n].dim] < nodes_[n].plane ? 0u : 1u);
    return n;
}

uint32_t Tree::insert(const float* p, uint32_t* splitNode) {
    const uint32_t index = uint32_t(samples());
    uint32_t leaf = leafOf(p);
    if (nodes_[leaf].count > capacity_)  // a leaf split() could not separate (coincident samples)
        throw Error("mdas: a leaf of " + std::to_string(capacity_ + 1) + " coincident samples cannot take another");
    points_.insert(points_.end(), p, p + D_);
    Node& n = nodes_[leaf];
    n.samples[n.count++] = index;
    if (splitNode) *splitNode = kNone;
    if (n.count > capacity_) {
        const size_t before = nodes_.size();
        split(leaf);
        if (nodes_.size() != before) {
            if (splitNode) *splitNode = leaf;
            leaf = leafOf(p);
        }
    }
    return leaf;
}

bool Tree::choosePlane(uint32_t node, uint32_t* begin, uint32_t* end, int& dim, float& plane) const {
    // Sides by decreasing scaled length (ties: lower dimension first); the
    // first along which the median separates the samples takes the split.
    std::array<int, kMaxDims> order{};
    for (int d = 0; d < D_; ++d) order[d] = d;
    auto side = [&](int d) { return double(hi(node)[d] - lo(node)[d]) * scale_[d]; };
    std::stable_sort(order.begin(), order.begin() + D_, [&](int a, int b) { return side(a) > side(b); });
    const size_t n = size_t(end - begin), md = n / 2;
    for (int k = 0; k < D_; ++k) {
        const int d = order[k];
        auto below = [&](uint32_t a, uint32_t b) { return point(a)[d] < point(b)[d]; };
        std::nth_element(begin, begin + md, end, below);
        const float upper = point(begin[md])[d];
        float lower = point(begin[0])[d];
        for (const uint32_t* i = begin; i < begin + md; ++i) lower = std::max(lower, point(*i)[d]);
        if (!(lower < upper)) continue;  // the middle samples share this coordinate
        // The midpoint, or the upper middle value where the midpoint rounds down
        // onto the lower one: samples below it go left, so both sides keep some.
        plane = 0.5f * (lower + upper);
        if (!(plane > lower)) plane = upper;
        dim = d;
        return true;
    }
    return false;  // coincident samples: no side separates them
}

uint32_t Tree::makeChildren(uint32_t node, int dim, float plane) {
    const uint32_t left = uint32_t(nodes_.size());
    nodes_[node].left = left;
    nodes_[node].dim = uint8_t(dim);
    nodes_[node].plane = plane;
    nodes_[node].count = 0;
    nodes_.emplace_back();
    nodes_.emplace_back();
    const size_t b = box_.size();
    box_.resize(b + size_t(4) * D_);
    std::copy(lo(node), lo(node) + 2 * D_, &box_[b]);           // left: the parent's box
    std::copy(lo(node), lo(node) + 2 * D_, &box_[b + 2 * D_]);  // right: the same
    box_[b + D_ + dim] = plane;                                  // left's hi[dim]
    box_[b + 2 * D_ + dim] = plane;                              // right's lo[dim]
    return left;
}

void Tree::split(uint32_t leaf) {
    Node n = nodes_[leaf];
    int dim = 0;
    float plane = 0.0f;
    // No side separates coincident samples: the leaf stays over capacity and
    // insert refuses it another sample (the sampler never picks it).
    if (!choosePlane(leaf, n.samples.data(), n.samples.data() + n.count, dim, plane)) return;
    const uint32_t left = makeChildren(leaf, dim, plane);
    for (int i = 0; i < n.count; ++i) {
        Node& child = nodes_[left + (point(n.samples[i])[dim] < plane ? 0u : 1u)];
        child.samples[child.count++] = n.samples[i];
    }
}

void Tree::build(const float* points, std::size_t n) {
    if (samples() != 0) throw Error("mdas: build needs an empty tree");
    points_.assign(points, points + n * D_);
    std::vector<uint32_t> index(n);
    for (size_t i = 0; i < n; ++i) index[i] = uint32_t(i);
    // Depth first over (node, range); a range of at most `capacity` samples is a leaf.
    struct Range { uint32_t node; size_t begin, end; };
    std::vector<Range> stack = {{0, 0, n}};
    while (!stack.empty()) {
        const Range r = stack.back();
        stack.pop_back();
        uint32_t* b = index.data() + r.begin;
        uint32_t* e = index.data() + r.end;
        int dim = 0;
        float plane = 0.0f;
        if (r.end - r.begin <= size_t(capacity_) || !choosePlane(r.node, b, e, dim, plane)) {
            if (r.end - r.begin > size_t(capacity_) + 1)
                throw Error("mdas: more than " + std::to_string(capacity_ + 1) + " coincident samples");
            for (const uint32_t* i = b; i < e; ++i) nodes_[r.node].samples[nodes_[r.node].count++] = *i;
            continue;
        }
        uint32_t* mid = std::partition(b, e, [&](uint32_t i) { return point(i)[dim] < plane; });
        const uint32_t left = makeChildren(r.node, dim, plane);
        const size_t m = r.begin + size_t(mid - b);
        stack.push_back({left + 1, m, r.end});
        stack.push_back({left, r.begin, m});
    }
}

void Tree::reserve(std::size_t n) {
    points_.reserve(n * size_t(D_));
    const size_t nodes = size_t(double(n) * kNodesPerSample) + 1;
    nodes_.reserve(nodes);
    box_.reserve(nodes * 2 * size_t(D_));
}

double Tree::bytesFor(std::size_t n, int D) {
    const double perNode = double(sizeof(Node)) + 2.0 * D * sizeof(float);
    const double heapPerSample = 0.5 * (sizeof(double) + sizeof(uint32_t) + 4);  // a leaf per 2.4 samples, rounded up
    return double(n) * (D * sizeof(float) + 3 * sizeof(float) + kNodesPerSample * perNode + heapPerSample);
}

double Tree::volume(uint32_t node) const {
    double v = 1.0;
    for (int d = 0; d < D_; ++d) v *= double(hi(node)[d] - lo(node)[d]) * scale_[d];
    return v;
}

float Tree::distance2(const float* a, const float* b) const {
    float s = 0.0f;
    for (int d = 0; d < D_; ++d) {
        const float e = (a[d] - b[d]) * scale_[d];
        s += e * e;
    }
    return s;
}

std::size_t Tree::bytes() const {
    return points_.capacity() * sizeof(float) + nodes_.capacity() * sizeof(Node) + box_.capacity() * sizeof(float);
}

void Tree::validate() const {
    auto fail = [](const std::string& m) { throw Error("mdas tree: " + m); };
    std::vector<uint8_t> seen(samples(), 0);
    std::vector<uint32_t> stack = {0};
    while (!stack.empty()) {
        const uint32_t id = stack.back();
        stack.pop_back();
        const Node& n = nodes_[id];
        const std::string at = "node " + std::to_string(id);
        if (!n.leaf()) {
            if (n.count != 0) fail(at + ": an inner node holds samples");
            if (n.left + 1 >= nodes_.size()) fail(at + ": child index out of range");
            const uint32_t l = n.left, r = n.left + 1;
            if (!(n.plane > lo(id)[n.dim] && n.plane < hi(id)[n.dim])) fail(at + ": plane outside its box");
            for (int d = 0; d < D_; ++d) {
                const float wantLeftHi = d == n.dim ? n.plane : hi(id)[d];
                const float wantRightLo = d == n.dim ? n.plane : lo(id)[d];
                if (lo(l)[d] != lo(id)[d] || hi(l)[d] != wantLeftHi || lo(r)[d] != wantRightLo || hi(r)[d] != hi(id)[d])
                    fail(at + ": children do not tile it");
            }
            stack.push_back(l);
            stack.push_back(r);
            continue;
        }
        if (n.count == 0 && !(id == 0 && samples() == 0)) fail(at + ": an empty leaf");
        if (n.count > capacity_ + 1) fail(at + ": more samples than capacity + 1");
        for (int i = 0; i < n.count; ++i) {
            const uint32_t s = n.samples[i];
            if (s >= samples()) fail(at + ": sample index out of range");
            if (seen[s]++) fail("sample " + std::to_string(s) + " in two leaves");
            for (int d = 0; d < D_; ++d)
                if (!(point(s)[d] >= lo(id)[d] && point(s)[d] < hi(id)[d]))
                    fail("sample " + std::to_string(s) + " outside its leaf " + std::to_string(id));
        }
    }
    for (size_t s = 0; s < seen.size(); ++s)
        if (!seen[s]) fail("sample " + std::to_string(s) + " in no leaf");
}

}  // namespace kdar::mdas
