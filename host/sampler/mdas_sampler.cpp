// mdas_sampler.cpp — the mdas baseline: multidimensional adaptive sampling
// after Hachisuka et al. (SIGGRAPH 2008), as the paper compares against it
// (issue "experiments", item 2; docs/baselines.md, "mdas").
//
// 1. Initial samples: one per pixel, uniform in the pixel and in every other
//    dimension, inserted into one kd-tree over the whole render space
//    (mdas_tree.h: leaves of at most 4 samples, median splits along the
//    longest scaled side).
// 2. Adaptive samples, one at a time until W·H·spp are spent, as in the paper:
//    the leaf of largest error receives one sample, placed by best candidate
//    (of 8 uniform points in the leaf, the one farthest from the leaf's
//    samples), evaluated and inserted; a full leaf splits. The error of a leaf
//    is Hachisuka's contrast times volume: Σ_c Σ_i |v_ic − m_c| / m_c over its
//    samples, divided by their count, plus 10⁻⁵, times the scaled volume.
//    Sequential: batches of the leaves of largest error (so that the tracer
//    could run in parallel) halved the samples an edge drew (tests/mdas_test.cpp,
//    RefinesWhereTheContrastIs: 44 instead of 63 spp with 5 leaves a pass).
//    Only the initial samples are traced in parallel.
// 3. Reconstruction (box, not the paper's anisotropic one: docs/baselines.md):
//    each leaf's mean, weighted by the volume of the leaf inside the pixel's
//    footprint (the pixel × the other dimensions' [0,1)), summed per pixel.
//
// Every random number is counter-based, keyed by the sample's index (the tree
// is built in one order): the image is the same for any thread count. Like
// every sampler that reconstructs from the values that steered it, it is
// biased, and a leaf carries its mean over its whole box (into pixels whose
// footprint is zero): docs/baselines.md gives the measured size.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <utility>
#include <vector>

#include "cpu_reference/parallel.h"
#include "kdar/bytes.h"
#include "kdar/error.h"
#include "sampler/image_scale.h"
#include "sampler/mdas_sampler.h"
#include "sampler/pixel_sampler.h"
#include "sampler/sampler_rng.h"

namespace kdar {

namespace {

constexpr int kLeafCapacity = 4;
constexpr int kCandidates = 8;
constexpr double kErrorFloor = 1.0e-5;

// Evaluates n points in parallel chunks; non-finite radiance is zeroed and counted.
class Evaluator {
public:
    Evaluator(const Integrand& f, int D) : f_(f), D_(D) {}
    void operator()(const float* points, std::size_t n, float* rgb, uint64_t firstIndex) {
        values_.resize(std::max(values_.size(), n));
        if (n < 64)  // one adaptive sample: no thread hand-off
            f_.evaluateRadiance(points, n, values_.data());  // its contrast and leaves read radiance only
        else
            parallelFor(n, [&](std::size_t b, std::size_t e) { f_.evaluateRadiance(points + b * D_, e - b, values_.data() + b); }, 64);
        for (std::size_t i = 0; i < n; ++i) {
            const float* c = values_[i].rgb;
            const bool finite = std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]);
            if (!finite && nonFinite++ == 0) firstNonFinite = firstIndex + i;
            for (int k = 0; k < 3; ++k) rgb[i * 3 + k] = finite ? c[k] : 0.0f;
        }
    }
    std::size_t bytes() const { return values_.capacity() * sizeof(SampleValue); }
    uint64_t nonFinite = 0, firstNonFinite = 0;

private:
    const Integrand& f_;
    int D_;
    std::vector<SampleValue> values_;
};

// Hachisuka's contrast × volume of a leaf.
double leafError(const mdas::Tree& tree, uint32_t leaf, const std::vector<float>& rgb) {
    const mdas::Node& n = tree.nodes()[leaf];
    double mean[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < n.count; ++i)
        for (int c = 0; c < 3; ++c) mean[c] += rgb[size_t(n.samples[i]) * 3 + c];
    double contrast = 0.0;
    for (int c = 0; c < 3; ++c) {
        mean[c] /= n.count;
        if (!(mean[c] > 0.0)) continue;
        double dev = 0.0;
        for (int i = 0; i < n.count; ++i) dev += std::abs(rgb[size_t(n.samples[i]) * 3 + c] - mean[c]);
        contrast += dev / mean[c];
    }
    return (contrast / n.count + kErrorFloor) * tree.volume(leaf);
}

// The best of kCandidates uniform points in the leaf: farthest (scaled) from its samples.
void bestCandidate(const mdas::Tree& tree, uint32_t leaf, uint32_t seed, uint32_t sample, float* out) {
    const int D = tree.D();
    const mdas::Node& n = tree.nodes()[leaf];
    float best = -1.0f, p[mdas::kMaxDims];
    for (int c = 0; c < kCandidates; ++c) {
        for (int d = 0; d < D; ++d) {
            const float lo = tree.lo(leaf)[d], hi = tree.hi(leaf)[d];
            const float v = lo + shader::rngFloat(seed, sample, uint32_t(c), RNG_MDAS + uint32_t(d)) * (hi - lo);
            p[d] = std::clamp(v, lo, std::nextafter(hi, lo));  // inside [lo, hi) despite rounding
        }
        float nearest = INFINITY;
        for (int i = 0; i < n.count; ++i) nearest = std::min(nearest, tree.distance2(p, tree.point(n.samples[i])));
        if (nearest > best) {
            best = nearest;
            std::copy(p, p + D, out);
        }
    }
}

}  // namespace

namespace mdas {

Sampled sample(const Integrand& f, const SamplerSettings& s) {
    checkPixelSettings(s, "mdas");
    const RenderSpace& space = f.space();
    const int D = space.D();
    if (D > kMaxDims) throw Error("mdas sampler: at most 7 dimensions");
    const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
    const int W = s.width, H = s.height;
    const uint64_t pixels = uint64_t(W) * H, total = pixels * uint64_t(s.spp);
    if (total >= uint64_t(UINT32_MAX))
        throw Error("mdas sampler: " + std::to_string(W) + "x" + std::to_string(H) + " at " + std::to_string(s.spp) +
                    " spp is " + std::to_string(total) + " samples; W·H·spp must be below 2^32 (one tree holds every sample)");
    // mdas keeps every sample in one tree (the paper's case against it): a job
    // whose tree cannot fit --mem is refused before anything is traced.
    const double need = Tree::bytesFor(size_t(total), D);
    if (need > double(s.memBytes))
        throw Error("mdas sampler: " + std::to_string(W) + "x" + std::to_string(H) + " at " + std::to_string(s.spp) +
                    " spp keeps " + std::to_string(total) + " samples in one tree, about " +
                    formatBytesExact((unsigned long long)need) + ", more than --mem " + formatBytesExact(s.memBytes) +
                    ": raise --mem or lower the resolution or spp");
    WorkerLimit limit(s.threads);
    const auto t0 = std::chrono::steady_clock::now();
    auto since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };

    // The kd-tree sampler's scaled units (x spans s·W, y s·H), so both measure alike.
    float scale[kMaxDims];
    const float imageScale = s.imageScale > 0.0f ? s.imageScale : sampler::defaultImageScale(space);
    for (int d = 0; d < D; ++d) scale[d] = d == ix ? imageScale * W : d == iy ? imageScale * H : 1.0f;
    Sampled m{Tree(D, scale, kLeafCapacity), {}};
    Tree& tree = m.tree;
    std::vector<float>& rgb = m.rgb;
    rgb.reserve(size_t(total) * 3);
    tree.reserve(size_t(total));
    Evaluator evaluate(f, D);

    // 1. One sample per pixel (or the whole budget when it is smaller).
    m.initial = std::min(pixels, total);
    {
        std::vector<float> points(size_t(m.initial) * D);
        for (uint64_t i = 0; i < m.initial; ++i) {
            float* p = &points[size_t(i) * D];
            for (int d = 0; d < D; ++d) p[d] = shader::rngFloat(s.seed, uint32_t(i), 0u, RNG_MDAS + uint32_t(d));
            p[ix] = (float(i % W) + p[ix]) / float(W);
            p[iy] = (float(i / W) + p[iy]) / float(H);
        }
        rgb.resize(size_t(m.initial) * 3);
        evaluate(points.data(), m.initial, rgb.data(), 0);
        tree.build(points.data(), m.initial);
    }
    m.initialSeconds = since(t0);
    if (s.progress) s.progress(double(m.initial) / double(total));

    // 2. Adaptive passes over the leaves of largest error.
    const auto t1 = std::chrono::steady_clock::now();
    using Entry = std::pair<double, uint32_t>;  // error, leaf (ties: the higher node id first, deterministic)
    std::priority_queue<Entry> heap;
    auto push = [&](uint32_t leaf) {
        if (tree.nodes()[leaf].count <= kLeafCapacity) heap.push({leafError(tree, leaf, rgb), leaf});
    };
    for (uint32_t n = 0; n < tree.nodes().size(); ++n)
        if (tree.nodes()[n].leaf()) push(n);
    std::size_t heapPeak = heap.size();
    float point[kMaxDims];
    while (tree.samples() < total && !heap.empty()) {
        const uint32_t leaf = heap.top().second;
        heap.pop();
        const uint32_t index = uint32_t(tree.samples());
        bestCandidate(tree, leaf, s.seed, index, point);
        rgb.resize(rgb.size() + 3);
        evaluate(point, 1, &rgb[size_t(index) * 3], index);
        uint32_t split = kNone;
        tree.insert(point, &split);
        if (split == kNone) {
            push(leaf);
        } else {
            push(tree.nodes()[split].left);
            push(tree.nodes()[split].left + 1);
        }
        heapPeak = std::max(heapPeak, heap.size());
        if (s.progress && (index & 0xFFFFu) == 0) s.progress(double(index) / double(total));
    }
    if (tree.samples() < total) throw Error("mdas sampler: every leaf is full of coincident samples");
    m.adaptiveSeconds = since(t1);
    m.nonFinite = evaluate.nonFinite;
    m.firstNonFinite = evaluate.firstNonFinite;
    m.workBytes = heapPeak * sizeof(Entry) + evaluate.bytes();
    return m;
}

Image reconstruct(const Sampled& m, int W, int H, int ix, int iy) {
    const Tree& tree = m.tree;
    const int D = tree.D();
    const size_t pixels = size_t(W) * H;
    std::vector<double> sum(pixels * 3, 0.0), weight(pixels, 0.0);
    Image image(W, H);
    std::vector<float>& sppAov = image.aov("spp");
    std::vector<float>& weightAov = image.aov("weight");
    for (uint32_t id = 0; id < tree.nodes().size(); ++id) {
        const Node& n = tree.nodes()[id];
        if (!n.leaf() || n.count == 0) continue;
        double mean[3] = {0.0, 0.0, 0.0};
        for (int i = 0; i < n.count; ++i) {
            const uint32_t j = n.samples[i];
            for (int c = 0; c < 3; ++c) mean[c] += m.rgb[size_t(j) * 3 + c];
            const float* p = tree.point(j);
            sppAov[size_t(std::min(int(p[iy] * H), H - 1)) * W + size_t(std::min(int(p[ix] * W), W - 1))] += 1.0f;
        }
        for (double& v : mean) v /= n.count;
        double other = 1.0;  // the leaf's extent in the non-image dimensions
        for (int d = 0; d < D; ++d)
            if (d != ix && d != iy) other *= double(tree.hi(id)[d]) - double(tree.lo(id)[d]);
        const double x0 = double(tree.lo(id)[ix]) * W, x1 = double(tree.hi(id)[ix]) * W;
        const double y0 = double(tree.lo(id)[iy]) * H, y1 = double(tree.hi(id)[iy]) * H;
        for (int py = int(y0); py < H && py < y1; ++py) {
            const double oy = std::min(y1, py + 1.0) - std::max(y0, double(py));
            for (int px = int(x0); px < W && px < x1; ++px) {
                const double a = (std::min(x1, px + 1.0) - std::max(x0, double(px))) * oy * other;
                if (!(a > 0.0)) continue;
                const size_t p = size_t(py) * W + px;
                for (int c = 0; c < 3; ++c) sum[p * 3 + c] += mean[c] * a;
                weight[p] += a;
            }
        }
    }
    for (size_t p = 0; p < pixels; ++p) {
        for (int c = 0; c < 3; ++c) image.rgb[p * 3 + c] = weight[p] > 0.0 ? float(sum[p * 3 + c] / weight[p]) : 0.0f;
        weightAov[p] = float(weight[p]);
    }
    image.flushDenormals();
    return image;
}

}  // namespace mdas

RenderResult renderMdas(const Integrand& f, const SamplerSettings& s) {
    const mdas::Sampled m = mdas::sample(f, s);
    const auto t0 = std::chrono::steady_clock::now();
    const int ix = f.space().indexOf(Dim::X), iy = f.space().indexOf(Dim::Y);
    RenderResult result;
    result.image = mdas::reconstruct(m, s.width, s.height, ix, iy);
    const double reconstructSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    RenderStats& st = result.stats;
    const double samples = double(m.tree.samples());
    st.set("D", m.tree.D());
    st.set("NT", samples);
    st.set("initial_samples", double(m.initial));
    st.set("leaves", double((m.tree.nodes().size() + 1) / 2));
    st.set("nonfinite", double(m.nonFinite));
    if (m.nonFinite) {  // the first non-finite sample's pixel
        const float* p = m.tree.point(uint32_t(m.firstNonFinite));
        st.set("nonfinite_first_x", double(std::min(int(p[ix] * s.width), s.width - 1)));
        st.set("nonfinite_first_y", double(std::min(int(p[iy] * s.height), s.height - 1)));
    }
    st.addStage("initial", m.initialSeconds);
    st.addStage("adaptive", m.adaptiveSeconds);
    st.addStage("reconstruct", reconstructSeconds);
    // Held at the end, the peak (the tree only grows): points, nodes, boxes,
    // values, the heap and pass buffers, and the reconstruction's double sums.
    st.peakBytes = m.tree.bytes() + m.rgb.capacity() * sizeof(float) + m.workBytes +
                   size_t(s.width) * s.height * 4 * sizeof(double);
    st.set("sampler_bytes_per_sample", double(st.peakBytes) / samples);
    return result;
}

}  // namespace kdar
