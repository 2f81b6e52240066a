// kd_waves.cpp — runKdWaves (kd_waves.h): moved out of kdtree_sampler.cpp;
// the per-subspace copy of the sub-image replaces the fold into the image,
// which kd_image.cpp now does in subspace order.
#include "sampler/kd_waves.h"

#include <algorithm>
#include <chrono>

#include "cpu_reference/kdtree/kd_wave.h"
#include "sampler/accuracy_shadow.h"
#include "sampler/fnv.h"
#include "sampler/validate_tree.h"

namespace kdar::sampler {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }


// Tree t's sub-image and counters, as the splat kernel and the rounds left them.
SubspaceImage takeSubspace(const kd::Wave& w, uint32_t t, int D) {
    SubspaceImage im;
    im.subspace = w.specs[t].subspace;
    im.px0 = w.field(t, KT_PX0);
    im.py0 = w.field(t, KT_PY0);
    im.pw = w.field(t, KT_PW);
    im.ph = w.field(t, KT_PH);
    const size_t base = w.field(t, KT_IMG_BASE), n = size_t(im.pw) * im.ph;
    im.records.assign(w.simg.begin() + std::ptrdiff_t(base * KD_IMG_WORDS),
                      w.simg.begin() + std::ptrdiff_t((base + n) * KD_IMG_WORDS));
    im.spp.assign(w.sspp.begin() + std::ptrdiff_t(base), w.sspp.begin() + std::ptrdiff_t(base + n));
    for (size_t o = 0; o < n; ++o) im.dropped += im.records[o * KD_IMG_WORDS + KD_IMG_DROPPED];
    im.rejected = w.field(t, KT_REJECTED);
    im.outliers = w.field(t, KT_OUTLIERS);
    im.nonfinite = w.field(t, KT_NONFINITE);
    im.dropped += w.field(t, KT_DROPPED);
    im.generations = w.field(t, KT_GEN);
    im.holes = w.field(t, KT_HOLES);
    uint64_t hash = kFnvBasis, positionHash = kFnvBasis;
    const uint32_t sb = w.field(t, KT_SAMPLE_BASE), se = sb + w.field(t, KT_SAMPLE_COUNT);
    for (uint32_t i = sb; i < se; ++i) {
        if ((w.sflag[i] & KD_S_DIRECT) != 0u) continue;  // in the kernel's hashes below, as unkept darts are
        if ((w.sflag[i] & (KD_S_OWN | KD_S_EVAL)) == (KD_S_OWN | KD_S_EVAL)) im.own++;
        hash = fnvWord(hash, w.sflag[i]);
        positionHash = fnvWord(positionHash, w.sflag[i] & ~uint32_t(KD_S_NONFINITE));
        for (int d = 0; d < D; ++d) {
            hash = fnvWord(hash, floatBits(w.spos[size_t(i) * KD_MAXD + d]));
            positionHash = fnvWord(positionHash, floatBits(w.spos[size_t(i) * KD_MAXD + d]));
        }
        for (int c = 0; c < 4; ++c) hash = fnvWord(hash, floatBits(w.sval[size_t(i) * 4 + c]));
    }
    // KD_FLAG_DIRECT: the darts went to their pixels (insert.h); the tree counted
    // and hashed them in dart order (both words stay at the basis otherwise).
    if ((w.params.iq.w & KD_FLAG_DIRECT) != 0u) im.own += w.field(t, KT_OWN_DONE);
    im.hash = fnvWord(hash, w.field(t, KT_HASH));
    im.positionHash = fnvWord(positionHash, w.field(t, KT_PHASH));
    return im;
}

}  // namespace

WaveTotals runKdWaves(const KdPlan& plan, const SamplerSettings& s, const std::vector<uint32_t>& ids,
                      WaveBackend& backend, AccuracyShadow* shadow,
                      const std::function<void(SubspaceImage&&)>& emit,
                      const std::function<void(size_t, size_t)>& progress) {
    const int D = plan.cfg.D;
    const uint32_t K = plan.darts;
    const Stage1& s1 = plan.s1;
    WaveTotals tot;
    tot.peakBytes = plan.fixedBytes;
    tot.heldAtPeak = s1.wave.sflag.size();
    const auto waves = planWaves(plan, s, ids, backend.maxBufferBytes());
    tot.waves = waves.size();
    kd::Wave w;  // one set of buffers for every wave: the later ones reuse the memory
    w.observer = shadow;  // the CPU loops call it around each generation pass
    uint32_t waveIndex = 0;
    size_t done = 0;
    for (const std::vector<uint32_t>& wave : waves) {
        auto t2 = Clock::now();
        std::vector<kd::TreeSpec> specs;
        for (uint32_t id : wave) specs.push_back(plan.subspaces[id].spec);
        kd::KdParams params = plan.cfg.params;
        params.fp.w = s1.levelScale;
        w.allocate(params, specs);
        if (shadow) shadow->beginWave(waveIndex++, w);
        const std::size_t waveBytes = plan.fixedBytes + w.bytes() + size_t(w.treeCount()) * K * (D + 8) * sizeof(float);
        if (waveBytes > tot.peakBytes) {
            tot.peakBytes = waveBytes;
            // The samples the sampler holds at that peak: the wave's slots and stage 1's,
            // and with KD_FLAG_DIRECT the darts its pixels take in (never stored).
            tot.heldAtPeak = w.sflag.size() + s1.wave.sflag.size();
            if ((params.iq.w & KD_FLAG_DIRECT) != 0u && (params.iq.w & KD_FLAG_DIRECT_KEEP) == 0u)
                for (const kd::TreeSpec& sp : specs) tot.heldAtPeak += sp.budget;
        }
        for (uint32_t t = 0; t < w.treeCount(); ++t) {
            const kd::TreeSpec& sp = w.specs[t];
            for (uint32_t src : plan.subspaces[wave[t]].initial) {
                const float* p = &s1.wave.spos[size_t(src) * KD_MAXD];
                bool in = true;
                for (int d = 0; d < D; ++d) in = in && p[d] >= sp.coreLo[d] && p[d] < sp.coreHi[d];
                uint32_t fl = KD_S_EVAL | (in ? KD_S_OWN : 0u) | (s1.wave.sflag[src] & KD_S_NONFINITE);
                uint32_t dst = w.addSample(t, p, fl);
                for (int c = 0; c < 4; ++c) {
                    w.sval[size_t(dst) * 4 + c] = s1.wave.sval[size_t(src) * 4 + c];
                    w.saux[size_t(dst) * 4 + c] = s1.wave.saux[size_t(src) * 4 + c];
                }
            }
        }
        backend.build(w);
        if (s.validate) validateWave(w, "stage 2 build", false);
        kd::RoundStats rs = backend.rounds(w);
        if (s.validate) validateWave(w, "stage 2 rounds", false);
        if (shadow) {
            shadow->checkFinishedGenerations(w);  // each tree's last generation (no pass follows it)
            shadow->checkTreeVolumes(w);
        }
        tot.stage2Seconds += since(t2);
        tot.rounds += rs.rounds;
        tot.darts += rs.darts;
        tot.stalled += rs.stalled;

        auto t3 = Clock::now();
        backend.noise(w);
        if (s.validate) validateWave(w, "stage 2 noise", false);
        tot.reconstructSeconds += since(t3);

        auto t4 = Clock::now();
        backend.splat(w);
        if (s.validate) validateWave(w, "stage 2 splat", false);
        if (shadow) shadow->checkSplat(w);
        for (uint32_t t = 0; t < w.treeCount(); ++t) emit(takeSubspace(w, t, D));
        tot.splatSeconds += since(t4);
        done += wave.size();
        if (progress) progress(done, ids.size());
    }
    return tot;
}

}  // namespace kdar::sampler
