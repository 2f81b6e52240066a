// validate_tree.cpp — see validate_tree.h. Reads the flat buffers only.
#include "sampler/validate_tree.h"

#include <cmath>
#include <cstring>
#include <vector>

#include <fmt/format.h>

#include "kdar/error.h"

namespace kdar::sampler {

// No float a kernel stored may be denormal (DESIGN.md §5): GPUs may flush them
// where the CPU keeps them, so one would break bit-identity, and the kernels
// flush explicitly where a result could fall below FLT_MIN. Every float array
// of the wave is scanned, and the mantissa words of the sub-image records
// (pairs of float mantissa and int exponent, splat.h).
std::vector<DenormalAt> denormalsIn(const kd::Wave& w, std::size_t limit) {
    std::vector<DenormalAt> found;
    // arrays() only describes the buffers (it is non-const for the device
    // copies that write them); nothing is written here.
    for (const kd::WaveArray& a : const_cast<kd::Wave&>(w).arrays()) {
        const bool mantissas = std::string(a.name) == "simg";
        if (a.type != kd::ElemType::F32 && !mantissas) continue;
        const auto* words = static_cast<const uint32_t*>(a.data);
        for (std::size_t i = 0; i < a.count && found.size() < limit; ++i) {
            if (mantissas && ((i % KD_IMG_WORDS) >= 2 * KD_ACC_N || (i % 2) != 0)) continue;
            float v;
            std::memcpy(&v, &words[i], 4);
            if (std::fpclassify(v) == FP_SUBNORMAL) found.push_back({a.name, i, a.stride, v});
        }
    }
    return found;
}

std::string DenormalAt::describe() const {
    return fmt::format("array {} holds the denormal {:a} at element {} (record {}, field {})", array, double(value), index,
                       index / stride, index % stride);
}

void validateWave(const kd::Wave& w, const std::string& stage, bool unitRoot) {
    for (const DenormalAt& d : denormalsIn(w, 1))
        throw Error(fmt::format("kd-tree validation failed ({}): {}", stage, d.describe()));
    const uint32_t D = w.params.ip.x;
    auto fail = [&](uint32_t t, const std::string& what) {
        throw Error(fmt::format("kd-tree validation failed ({}, tree {}): {}", stage, t, what));
    };
    for (uint32_t t = 0; t < w.treeCount(); ++t) {
        const uint32_t nb = w.field(t, KT_NODE_BASE), nc = w.field(t, KT_NODE_COUNT);
        const uint32_t sb = w.field(t, KT_SAMPLE_BASE), sc = w.field(t, KT_SAMPLE_COUNT);
        if (nc == 0 || nc > w.field(t, KT_NODE_CAP)) fail(t, fmt::format("node count {} outside capacity", nc));
        if (sc > w.field(t, KT_SAMPLE_CAP)) fail(t, fmt::format("sample count {} over capacity", sc));
        auto lo = [&](uint32_t n, uint32_t d) { return w.nlo[size_t(n) * KD_MAXD + d]; };
        auto hi = [&](uint32_t n, uint32_t d) { return w.nhi[size_t(n) * KD_MAXD + d]; };
        if (w.nlink[nb * 4 + 3] != KD_NONE) fail(t, "root has a parent");
        // KD_FLAG_DIRECT_KEEP's dart records are kept unlinked (insert.h): not in the tree.
        uint32_t linked = 0;
        for (uint32_t s = sb; s < sb + sc; ++s) linked += (w.sflag[s] & KD_S_DIRECT) == 0u ? 1u : 0u;
        if (w.nlink[nb * 4 + 2] != linked)
            fail(t, fmt::format("root counts {} samples, tree has {} linked", w.nlink[nb * 4 + 2], linked));
        if (unitRoot)
            for (uint32_t d = 0; d < D; ++d)
                if (lo(nb, d) != 0.0f || hi(nb, d) != 1.0f) fail(t, "root is not [0,1)^D: subspaces do not tile the space");
        std::vector<uint8_t> seen(sc, 0);
        double leafVol = 0.0, rootVol = 1.0;
        for (uint32_t d = 0; d < D; ++d) rootVol *= double(hi(nb, d)) - double(lo(nb, d));
        for (uint32_t n = nb; n < nb + nc; ++n) {
            for (uint32_t d = 0; d < D; ++d)
                if (!(lo(n, d) < hi(n, d))) fail(t, fmt::format("node {} has an empty box in dim {}", n - nb, d));
            const uint32_t c0 = w.nlink[n * 4];
            if (c0 != KD_NONE) {
                if (c0 < nb || c0 + 1 >= nb + nc || c0 <= n) fail(t, fmt::format("node {} has children out of range", n - nb));
                if (w.nlink[c0 * 4 + 3] != n || w.nlink[(c0 + 1) * 4 + 3] != n)
                    fail(t, fmt::format("children of node {} do not point back", n - nb));
                if (w.nlink[n * 4 + 2] != w.nlink[c0 * 4 + 2] + w.nlink[(c0 + 1) * 4 + 2])
                    fail(t, fmt::format("node {} count differs from its children's sum", n - nb));
                if (w.nlink[n * 4 + 1] != KD_NONE) fail(t, fmt::format("internal node {} holds samples", n - nb));
                int split = -1;
                for (uint32_t d = 0; d < D; ++d) {
                    bool same = lo(c0, d) == lo(n, d) && hi(c0, d) == hi(n, d) && lo(c0 + 1, d) == lo(n, d) &&
                                hi(c0 + 1, d) == hi(n, d);
                    if (same) continue;
                    bool cut = lo(c0, d) == lo(n, d) && hi(c0 + 1, d) == hi(n, d) && hi(c0, d) == lo(c0 + 1, d);
                    if (!cut || split >= 0) fail(t, fmt::format("children of node {} do not tile it", n - nb));
                    split = int(d);
                }
                if (split < 0) fail(t, fmt::format("children of node {} do not split it", n - nb));
                continue;
            }
            double v = 1.0;
            for (uint32_t d = 0; d < D; ++d) v *= double(hi(n, d)) - double(lo(n, d));
            leafVol += v;
            uint32_t len = 0;
            for (uint32_t s = w.nlink[n * 4 + 1]; s != KD_NONE; s = w.snext[s]) {
                if (s < sb || s >= sb + sc) fail(t, fmt::format("leaf {} links sample {} outside the tree", n - nb, s));
                if (seen[s - sb]++) fail(t, fmt::format("sample {} is in more than one leaf", s - sb));
                if (++len > sc) fail(t, fmt::format("leaf {} has a cyclic sample list", n - nb));
                for (uint32_t d = 0; d < D; ++d) {
                    float c = w.spos[size_t(s) * KD_MAXD + d];
                    if (!(c >= lo(n, d) && c < hi(n, d)))
                        fail(t, fmt::format("sample {} lies outside its leaf {} in dim {}", s - sb, n - nb, d));
                }
            }
            if (len != w.nlink[n * 4 + 2]) fail(t, fmt::format("leaf {} counts {} samples, lists {}", n - nb, w.nlink[n * 4 + 2], len));
        }
        for (uint32_t i = 0; i < sc; ++i) {
            if (!seen[i] && (w.sflag[sb + i] & KD_S_DIRECT) == 0u) fail(t, fmt::format("sample {} is in no leaf", i));
            const uint32_t s = sb + i;
            bool inCore = true;
            for (uint32_t d = 0; d < D; ++d) {
                float c = w.spos[size_t(s) * KD_MAXD + d];
                inCore = inCore && c >= w.treeF[t * KD_TREE_F + d] && c < w.treeF[t * KD_TREE_F + 8 + d];
            }
            if (((w.sflag[s] & KD_S_OWN) != 0) != inCore)
                fail(t, fmt::format("sample {} is {} the core but flagged {}", i, inCore ? "inside" : "outside",
                                    inCore ? "borrowed/fake" : "own"));
        }
        if (std::abs(leafVol - rootVol) > 1e-9 * rootVol + 1e-30)
            fail(t, fmt::format("leaf volumes sum to {} of the root's {}", leafVol, rootVol));
    }
}

}  // namespace kdar::sampler
