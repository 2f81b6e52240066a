// kd_image.cpp — SubspaceAssembler (kd_image.h). The fold and the final image
// are those kdtree_sampler.cpp had per wave, now per subspace in id order.
#include "sampler/kd_image.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "cpu_reference/kdtree/kd_wave.h"
#include "cpu_reference/parallel.h"
#include "kdar/error.h"
#include "sampler/fnv.h"

namespace kdar::sampler {

SubspaceAssembler::SubspaceAssembler(int width, int height, size_t subspaces)
    : W_(width), H_(height), subspaces_(subspaces),
      acc_(size_t(width) * size_t(height) * KD_ACC_N, 0.0), spp_(size_t(width) * size_t(height), 0),
      seen_(subspaces, false), hash_(kFnvBasis), positionHash_(kFnvBasis) {}

void SubspaceAssembler::add(SubspaceImage&& im, const KdPlan& plan) {
    const std::string what = "sub-image of subspace " + std::to_string(im.subspace);
    if (im.subspace >= subspaces_)
        throw Error(what + ": the render has " + std::to_string(subspaces_) + " subspaces");
    if (seen_[im.subspace]) throw Error(what + ": it arrived twice");
    const kd::TreeSpec& sp = plan.subspaces[im.subspace].spec;
    if (im.px0 != sp.px0 || im.py0 != sp.py0 || im.pw != sp.pw || im.ph != sp.ph ||
        im.records.size() != size_t(im.pw) * im.ph * KD_IMG_WORDS || im.spp.size() != size_t(im.pw) * im.ph)
        throw Error(what + ": its pixel rectangle is not the plan's (the workers disagree on the plan: the same "
                           "kdar build, scene and options must run on every worker)");
    seen_[im.subspace] = true;
    if (im.subspace != next_) {
        heldBytes_ += im.bytes();
        peakHeldBytes_ = std::max(peakHeldBytes_, heldBytes_);
        early_.emplace(im.subspace, std::move(im));
        return;
    }
    fold(im);
    ++next_;
    for (auto it = early_.find(uint32_t(next_)); it != early_.end(); it = early_.find(uint32_t(next_))) {
        fold(it->second);
        heldBytes_ -= it->second.bytes();
        early_.erase(it);
        ++next_;
    }
}

void SubspaceAssembler::fold(const SubspaceImage& im) {
    // Rows in parallel (each pixel is in one row); small sub-images, of which a
    // render may have 10^5, in one task.
    const size_t rowGrain = std::max<size_t>(1, 4096 / std::max<uint32_t>(im.pw, 1));
    parallelFor(size_t(im.ph), [&](size_t rb, size_t re) {
        for (size_t r = rb; r < re; ++r)
            for (uint32_t c = 0; c < im.pw; ++c) {
                const size_t o = r * im.pw + c;
                const size_t p = (im.py0 + r) * size_t(W_) + (im.px0 + c);
                const uint32_t* rec = &im.records[o * KD_IMG_WORDS];
                for (uint32_t i = 0; i < KD_ACC_N; ++i) {
                    float m;
                    std::memcpy(&m, &rec[2 * i], 4);
                    acc_[p * KD_ACC_N + i] += std::ldexp(double(m), int32_t(rec[2 * i + 1]));
                }
                spp_[p] += im.spp[o];
            }
    }, rowGrain);
    rejected_ += im.rejected;
    outliers_ += im.outliers;
    nonfinite_ += im.nonfinite;
    dropped_ += im.dropped;
    generations_ = std::max(generations_, im.generations);
    holes_ += im.holes;
    own_ += im.own;
    for (uint32_t v : {im.subspace, uint32_t(im.hash), uint32_t(im.hash >> 32)}) hash_ = fnvWord(hash_, v);
    for (uint32_t v : {im.subspace, uint32_t(im.positionHash), uint32_t(im.positionHash >> 32)})
        positionHash_ = fnvWord(positionHash_, v);
}

RenderResult SubspaceAssembler::finish(const KdPlan& plan, const WaveTotals& tot) {
    if (!complete())
        throw Error("kd-tree sampler: the image lacks the sub-image of subspace " + std::to_string(next_) + " (" +
                    std::to_string(next_) + " of " + std::to_string(subspaces_) + " folded)");
    const int W = W_, H = H_, D = plan.cfg.D;
    const Stage1& s1 = plan.s1;
    RenderResult result;
    RenderStats& st = result.stats;
    result.image = Image(W, H);
    std::vector<float>& sppAov = result.image.aov("spp");
    std::vector<float>& weightAov = result.image.aov("weight");
    std::vector<float>& subAov = result.image.aov("subspace");
    std::vector<float>& errAov = result.image.aov("error");
    std::vector<uint32_t> subOfNode(s1.wave.field(0, KT_NODE_COUNT), 0);
    for (size_t i = 0; i < s1.subspaces.size(); ++i) subOfNode[s1.subspaces[i].node] = uint32_t(i);
    std::vector<uint32_t> fallbackCount(size_t(H), 0);  // per row: pixels that no sample landed in
    parallelFor(size_t(H), [&](size_t yb, size_t ye) {
        for (size_t y = yb; y < ye; ++y)
            for (int x = 0; x < W; ++x) {
                const size_t p = y * size_t(W) + size_t(x);
                const double* a = &acc_[p * KD_ACC_N];
                // The estimator where a sample landed in the pixel, else the leaf means
                // of the cells that cover it (docs/sampler.md, "Reconstruction").
                const double den = a[KD_ACC_DEN], cover = a[KD_ACC_COVER];
                if (!(den > 0.0)) fallbackCount[y]++;
                for (int c = 0; c < 3; ++c)
                    result.image.rgb[p * 3 + c] = den > 0.0     ? float(a[KD_ACC_NUM + c] / den)
                                                  : cover > 0.0 ? float(a[KD_ACC_FB + c] / cover)
                                                                : 0.0f;
                weightAov[p] = float(cover);
                errAov[p] = cover > 0.0 ? float(a[KD_ACC_ERR] / cover) : 0.0f;
                sppAov[p] = float(spp_[p]);
                float c[8] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
                c[0] = (float(x) + 0.5f) / float(W);
                c[1] = (float(y) + 0.5f) / float(H);
                subAov[p] = float(subOfNode[locateLeaf(s1.wave, c)]);
            }
    }, 1);
    result.image.flushDenormals();

    uint64_t fallbackPixels = 0;
    for (uint32_t c : fallbackCount) fallbackPixels += c;
    std::vector<uint64_t> budgets;
    for (const auto& sub : s1.subspaces) budgets.push_back(sub.budget);
    std::sort(budgets.begin(), budgets.end());
    const double NT = double(s1.sizing.NT);
    st.set("D", D);
    st.set("NT", NT);
    st.set("NI", double(s1.sizing.NI));
    st.set("NDelta", double(subspaces_));
    st.set("NDelta_eq1", double(s1.sizing.NDelta));
    st.set("image_scale", plan.cfg.imageScale);
    st.set("budget_min", budgets.empty() ? 0.0 : double(budgets.front()));
    st.set("budget_median", budgets.empty() ? 0.0 : double(budgets[budgets.size() / 2]));
    st.set("budget_max", budgets.empty() ? 0.0 : double(budgets.back()));
    st.set("samples", double(own_));
    st.set("darts", double(tot.darts));
    st.set("darts_per_round", double(plan.darts));
    st.set("rejected", double(rejected_ + s1.wave.field(0, KT_REJECTED)));
    st.set("outliers", double(outliers_));
    st.set("nonfinite", double(nonfinite_));
    st.set("dropped", double(dropped_));
    st.set("stalled", double(tot.stalled));
    st.set("rounds", double(tot.rounds));
    st.set("generations", double(generations_));
    st.set("steered", (plan.cfg.params.iq.w & KD_FLAG_STEER) != 0u ? 1.0 : 0.0);  // steer.h: what ran, not what was asked
    st.set("strata_without_darts", double(holes_));
    st.set("fallback_pixels", double(fallbackPixels));
    st.set("waves", double(tot.waves));
    st.set("sample_hash", double(hash_ >> 12));
    st.set("position_hash", double(positionHash_ >> 12));  // positions and flags only: the radiance scale test
    st.peakBytes = tot.peakBytes;
    st.set("bytes_per_sample", double(tot.peakBytes) / NT);
    // The sampler's state at its peak over the samples it holds then (waves cap the
    // peak, so peak/NT hides the per-sample cost when there are several).
    st.set("sampler_bytes_per_sample", double(tot.peakBytes) / double(std::max<std::size_t>(tot.heldAtPeak, 1)));
    return result;
}

}  // namespace kdar::sampler
