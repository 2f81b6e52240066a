// mitchell_sampler.cpp — image-plane adaptive sampling after Mitchell,
// "Generating antialiased images at low sampling densities" (SIGGRAPH 1987):
// a base rate everywhere, then the rest of the budget on pixels whose
// neighbourhood contrast exceeds a threshold (issue "experiments", item 2).
//
// Pass 1: every pixel takes b = max(1, ⌊spp/4⌋) samples, the first b points of
// its Owen-scrambled Sobol sequence (the sobol sampler's points). Contrast of
// a pixel: per channel (max − min)/(max + min) over the base means of the
// pixel and its 8 neighbours, flagged when any channel exceeds Mitchell's
// thresholds (0.4, 0.3, 0.6 for R, G, B). Pass 2: the W·H·(spp − b) samples
// left go to the flagged pixels in equal shares (largest remainder, in pixel
// order: deterministic), or to every pixel when none is flagged; each
// continues its own Sobol sequence at j = b. The pixel is the mean of all its
// samples, so exactly W·H·spp samples are spent, as by every sampler.
//
// Like every adaptive scheme that reuses the samples that steered it, the
// estimate is biased where pass 1 missed a feature in a whole neighbourhood;
// docs/baselines.md gives the measured size. It is the baseline a user of
// image-space adaptive renderers would compare against, not a reference.
#include <algorithm>
#include <chrono>
#include <vector>

#include "kdar/error.h"
#include "sampler/pixel_sampler.h"
#include "sampler/sobol_points.h"

namespace kdar {

namespace {

constexpr double kThreshold[3] = {0.4, 0.3, 0.6};

std::vector<uint8_t> flagContrast(const PixelSums& base) {
    const int W = base.width, H = base.height;
    std::vector<float> mean(size_t(W) * H * 3, 0.0f);
    for (size_t p = 0; p < size_t(W) * H; ++p)
        for (int c = 0; c < 3; ++c) mean[p * 3 + c] = base.kept[p] ? float(base.rgb[p * 3 + c] / base.kept[p]) : 0.0f;
    std::vector<uint8_t> flagged(size_t(W) * H, 0);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 3; ++c) {
                float lo = mean[(size_t(y) * W + x) * 3 + c], hi = lo;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int nx = x + dx, ny = y + dy;
                        if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
                        const float v = mean[(size_t(ny) * W + nx) * 3 + c];
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                    }
                if (hi + lo > 0.0f && double(hi - lo) / double(hi + lo) > kThreshold[c]) flagged[size_t(y) * W + x] = 1;
            }
    return flagged;
}

}  // namespace

RenderResult renderMitchell(const Integrand& f, const SamplerSettings& s) {
    checkPixelSettings(s, "mitchell");
    if (f.space().D() > sobol::kDims) throw Error("mitchell sampler: at most 7 dimensions");
    const auto start = std::chrono::steady_clock::now();
    const SobolPoints where(s.seed, f.space().D());
    const uint32_t spp = uint32_t(s.spp), base = std::max(1u, spp / 4);
    const size_t pixels = size_t(s.width) * s.height;
    PixelSums sums(s.width, s.height);
    accumulatePixels(f, s, where, {[](uint32_t) { return 0u; }, [base](uint32_t) { return base; }}, sums, 0.0,
                     double(base) / spp);

    // The rest of the budget, in equal shares over the flagged pixels.
    const std::vector<uint8_t> flagged = flagContrast(sums);
    const uint64_t flaggedCount = uint64_t(std::count(flagged.begin(), flagged.end(), uint8_t(1)));
    const bool everywhere = flaggedCount == 0;
    const uint64_t rest = uint64_t(pixels) * (spp - base), receivers = everywhere ? pixels : flaggedCount;
    const uint64_t share = rest / receivers;
    uint64_t remainder = rest % receivers;
    std::vector<uint32_t> extra(pixels, 0);
    for (size_t p = 0; p < pixels; ++p)
        if (everywhere || flagged[p]) {
            // A share beyond 2^31 − b samples would not index a Sobol sequence: capped
            // (only reachable with a handful of flagged pixels at spp near 2^31).
            const uint64_t e = share + (remainder > 0 ? 1 : 0);
            if (remainder > 0) --remainder;
            extra[p] = uint32_t(std::min<uint64_t>(e, uint64_t(INT32_MAX) - base));
        }
    accumulatePixels(f, s, where, {[base](uint32_t) { return base; }, [&extra](uint32_t p) { return extra[p]; }}, sums,
                     double(base) / spp, 1.0);

    RenderResult r = finishPixels(f, sums, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    r.stats.set("base_spp", double(base));
    r.stats.set("flagged_pixels", double(flaggedCount));
    return r;
}

}  // namespace kdar
