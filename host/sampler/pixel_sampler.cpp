// pixel_sampler.cpp — see pixel_sampler.h.
//
// Pixel p takes its samples at PixelPoints::point(p, j), x and y offset into
// the pixel. Each row is evaluated in bounded batches and reduced by one
// worker, pixel by pixel in sample order, so the image is bitwise the same for
// any thread count. Samples of non-finite radiance are removed and counted
// (stats "nonfinite", the first one's pixel).
#include "sampler/pixel_sampler.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>

#include "cpu_reference/parallel.h"
#include "kdar/error.h"
#include "kdar/luminance.h"

namespace kdar {

namespace {
// Samples per evaluation batch: a row of 640 pixels at 64 spp in one batch, and
// a bounded batch (about 4 MB of points and values) at any spp.
constexpr uint64_t kBatch = uint64_t(1) << 16;
}  // namespace

PixelSums::PixelSums(int w, int h)
    : width(w), height(h), rgb(size_t(w) * h * 3, 0.0), kept(size_t(w) * h, 0u), shift(size_t(w) * h, 0.0),
      sumY(size_t(w) * h, 0.0), sumY2(size_t(w) * h, 0.0) {}

void checkPixelSettings(const SamplerSettings& s, const char* name) {
    if (s.width <= 0 || s.height <= 0) throw Error(std::string(name) + " sampler: resolution must be positive");
    if (s.spp <= 0) throw Error(std::string(name) + " sampler: spp must be at least 1");
}

void accumulatePixels(const Integrand& f, const SamplerSettings& s, const PixelPoints& where,
                      const SampleRange& range, PixelSums& sums, double progressFrom, double progressTo) {
    const RenderSpace& space = f.space();
    const int D = space.D();
    const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
    const int W = sums.width, H = sums.height;
    WorkerLimit limit(s.threads);
    std::atomic<size_t> rowsDone{0};
    std::mutex merge;
    // The batch: at most a row's samples (the buffers are allocated per task, and
    // a 640-pixel row at 4 spp must not pay for 2^16 samples of page faults).
    uint64_t widestRow = 0;
    for (size_t y = 0; y < size_t(H); ++y) {
        uint64_t row = 0;
        for (size_t x = 0; x < size_t(W); ++x) row += range.count(uint32_t(y * W + x));
        widestRow = std::max(widestRow, row);
    }
    const size_t batch = size_t(std::clamp<uint64_t>(widestRow, 1, kBatch));
    sums.batch = std::max(sums.batch, batch);
    parallelFor(size_t(H), [&](size_t rowBegin, size_t rowEnd) {
        std::vector<float> points(batch * D);
        std::vector<SampleValue> values(batch);
        std::vector<uint32_t> owner(batch), index(batch);
        uint64_t evaluated = 0, nonFinite = 0, firstNonFinite = UINT64_MAX;
        for (size_t y = rowBegin; y < rowEnd; ++y) {
            // A cursor over (pixel x, sample j) fills each batch; a batch may span pixels.
            uint32_t x = 0, j = 0, end = 0;
            auto settle = [&] {  // move the cursor to the next pixel with samples left
                while (x < uint32_t(W)) {
                    const uint32_t pixel = uint32_t(y * W + x);
                    if (j == 0 && end == 0) {
                        j = range.first(pixel);
                        end = j + range.count(pixel);
                    }
                    if (j < end) return;
                    ++x;
                    j = end = 0;
                }
            };
            settle();
            while (x < uint32_t(W)) {
                size_t n = 0;
                for (; n < batch && x < uint32_t(W); ++n) {
                    const uint32_t pixel = uint32_t(y * W + x);
                    float* p = &points[n * D];
                    where.point(pixel, j, p);
                    // Map the pixel-relative offset into [0,1) image coordinates.
                    // (x + u) / W rounds below 1 for u < 1 with W < 2^24.
                    p[ix] = (float(x) + p[ix]) / float(W);
                    p[iy] = (float(y) + p[iy]) / float(H);
                    owner[n] = pixel;
                    index[n] = j;
                    ++j;
                    settle();
                }
                f.evaluateRadiance(points.data(), n, values.data());  // radiance is all a pixel mean reads
                evaluated += n;
                for (size_t i = 0; i < n; ++i) {
                    const size_t pixel = owner[i];
                    const float* c = values[i].rgb;
                    // A non-finite sample is removed (as the kd-tree sampler does):
                    // the pixel is the mean of its finite samples.
                    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
                        ++nonFinite;
                        firstNonFinite = std::min(firstNonFinite, uint64_t(pixel) << 32 | index[i]);
                        continue;
                    }
                    for (int k = 0; k < 3; ++k) sums.rgb[pixel * 3 + k] += double(c[k]);
                    const double lum = srgbLuminance(c[0], c[1], c[2]);
                    if (sums.kept[pixel] == 0) sums.shift[pixel] = lum;
                    sums.sumY[pixel] += lum - sums.shift[pixel];
                    sums.sumY2[pixel] += (lum - sums.shift[pixel]) * (lum - sums.shift[pixel]);
                    sums.kept[pixel]++;
                }
            }
            const size_t done = rowsDone.fetch_add(1) + 1;
            if (s.progress) s.progress(progressFrom + (progressTo - progressFrom) * double(done) / double(H));
        }
        std::lock_guard<std::mutex> lock(merge);
        sums.evaluated += evaluated;
        sums.nonFinite += nonFinite;
        sums.firstNonFinite = std::min(sums.firstNonFinite, firstNonFinite);
    }, 1);
}

RenderResult finishPixels(const Integrand& f, const PixelSums& sums, double seconds) {
    const int W = sums.width, H = sums.height, D = f.space().D();
    RenderResult result;
    result.image = Image(W, H);
    std::vector<float>& sppAov = result.image.aov("spp");
    std::vector<float>& weightAov = result.image.aov("weight");
    std::vector<float>& varianceAov = result.image.aov("variance");
    for (size_t pixel = 0; pixel < size_t(W) * H; ++pixel) {
        const uint32_t kept = sums.kept[pixel];
        const double n = double(kept);
        for (int c = 0; c < 3; ++c) result.image.rgb[pixel * 3 + c] = kept ? float(sums.rgb[pixel * 3 + c] / n) : 0.0f;
        sppAov[pixel] = float(kept);
        weightAov[pixel] = kept ? 1.0f : 0.0f;
        // The variance of the pixel's mean luminance, estimated as for
        // independent samples: s²/n (an upper bound for sobol and stratified,
        // whose means vary less); 0 below two samples.
        const double ss = sums.sumY2[pixel] - sums.sumY[pixel] * sums.sumY[pixel] / std::max(n, 1.0);
        varianceAov[pixel] = kept > 1 ? float(std::max(0.0, ss / (n - 1.0)) / n) : 0.0f;
    }
    result.image.flushDenormals();
    result.stats.set("D", D);
    result.stats.set("NT", double(sums.evaluated));
    result.stats.set("nonfinite", double(sums.nonFinite));
    if (sums.nonFinite) {
        const uint64_t pixel = sums.firstNonFinite >> 32;
        result.stats.set("nonfinite_first_x", double(pixel % uint64_t(W)));
        result.stats.set("nonfinite_first_y", double(pixel / uint64_t(W)));
    }
    result.stats.addStage("sample+trace+film", seconds);
    result.stats.peakBytes = sums.batch * (D * sizeof(float) + sizeof(SampleValue) + 8) * size_t(hardwareThreads()) +
                             size_t(W) * H * (3 * sizeof(float) * 2 + 6 * sizeof(double));
    return result;
}

RenderResult renderPixelSampler(const Integrand& f, const SamplerSettings& s, const char* name,
                                const PixelPoints& where) {
    checkPixelSettings(s, name);
    const auto start = std::chrono::steady_clock::now();
    PixelSums sums(s.width, s.height);
    const uint32_t spp = uint32_t(s.spp);
    accumulatePixels(f, s, where, {[](uint32_t) { return 0u; }, [spp](uint32_t) { return spp; }}, sums);
    return finishPixels(f, sums, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace kdar
