// pixel_sampler.cpp — see pixel_sampler.h.
//
// Pixel p takes samples j = 0..spp-1 at PixelPoints::point(p, j), x and y
// offset into the pixel. Each pixel is evaluated and summed by one worker in
// sample order, so the image is bitwise the same for any thread count. Samples
// of non-finite radiance are removed and counted (stats "nonfinite", the first
// one's pixel).
#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "sampler/pixel_sampler.h"

#include "cpu_reference/parallel.h"
#include "kdar/error.h"

namespace kdar {

namespace {
// Samples per evaluation batch: a row of 640 pixels at 64 spp in one batch, and
// a bounded batch (about 4 MB of points and values) at any spp.
constexpr uint64_t kBatch = uint64_t(1) << 16;
}  // namespace

RenderResult renderPixelSampler(const Integrand& f, const SamplerSettings& s, const char* name,
                                const PixelPoints& where) {
    if (s.width <= 0 || s.height <= 0) throw Error(std::string(name) + " sampler: resolution must be positive");
    if (s.spp <= 0) throw Error(std::string(name) + " sampler: spp must be at least 1");
    const auto start = std::chrono::steady_clock::now();
    const RenderSpace& space = f.space();
    const int D = space.D();
    const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
    const int W = s.width, H = s.height, spp = s.spp;

    RenderResult result;
    result.image = Image(W, H);
    std::vector<float>& sppAov = result.image.aov("spp");
    std::vector<float>& weightAov = result.image.aov("weight");
    std::vector<float>& varianceAov = result.image.aov("variance");
    WorkerLimit limit(s.threads);
    std::atomic<size_t> rowsDone{0};
    // Non-finite samples: counted, and the first in (row, pixel, sample) order
    // remembered, whatever the scheduling.
    std::mutex nonFiniteMutex;
    uint64_t nonFinite = 0, firstNonFinite = UINT64_MAX;

    // One image row per task, evaluated in batches of at most kBatch samples (as a
    // trace dispatch would; the batch bounds the memory at any spp) and reduced
    // per pixel in sample order, in double: the sum of 2^24 samples of 1 would
    // stall in float.
    const uint64_t rowSamples = uint64_t(W) * uint64_t(spp);
    const size_t batch = size_t(std::min<uint64_t>(rowSamples, kBatch));
    parallelFor(size_t(H), [&](size_t rowBegin, size_t rowEnd) {
        std::vector<float> points(batch * D);
        std::vector<SampleValue> values(batch);
        std::vector<double> sum(size_t(W) * 3);
        std::vector<uint32_t> kept(static_cast<size_t>(W));
        // Luminance moments about the pixel's first finite sample (a shift keeps
        // Σ(Y−K)² − (Σ(Y−K))²/n free of cancellation when the variance is tiny).
        std::vector<double> shift(static_cast<size_t>(W)), sumY(static_cast<size_t>(W)), sumY2(static_cast<size_t>(W));
        for (size_t y = rowBegin; y < rowEnd; ++y) {
            std::fill(sum.begin(), sum.end(), 0.0);
            std::fill(kept.begin(), kept.end(), 0u);
            std::fill(sumY.begin(), sumY.end(), 0.0);
            std::fill(sumY2.begin(), sumY2.end(), 0.0);
            uint64_t rowNonFinite = 0, rowFirst = UINT64_MAX;
            for (uint64_t b = 0; b < rowSamples; b += batch) {
                const size_t n = size_t(std::min<uint64_t>(batch, rowSamples - b));
                for (size_t i = 0; i < n; ++i) {
                    const uint32_t x = uint32_t((b + i) / uint64_t(spp)), j = uint32_t((b + i) % uint64_t(spp));
                    const uint32_t pixel = uint32_t(y * W + x);
                    float* p = &points[i * D];
                    where.point(pixel, j, p);
                    // Map the pixel-relative offset into [0,1) image coordinates.
                    // (x + u) / W rounds below 1 for u < 1 with W < 2^24.
                    p[ix] = (float(x) + p[ix]) / float(W);
                    p[iy] = (float(y) + p[iy]) / float(H);
                }
                f.evaluate(points.data(), n, values.data());
                for (size_t i = 0; i < n; ++i) {
                    const size_t x = size_t((b + i) / uint64_t(spp));
                    const float* c = values[i].rgb;
                    // A non-finite sample is removed (as the kd-tree sampler does):
                    // the pixel is the mean of its finite samples.
                    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
                        if (rowNonFinite++ == 0) rowFirst = y * rowSamples + b + i;
                        continue;
                    }
                    for (int k = 0; k < 3; ++k) sum[x * 3 + k] += double(c[k]);
                    const double lum = 0.2126 * double(c[0]) + 0.7152 * double(c[1]) + 0.0722 * double(c[2]);
                    if (kept[x] == 0) shift[x] = lum;
                    sumY[x] += lum - shift[x];
                    sumY2[x] += (lum - shift[x]) * (lum - shift[x]);
                    kept[x]++;
                }
            }
            for (int x = 0; x < W; ++x) {
                const size_t pixel = y * W + x;
                for (int c = 0; c < 3; ++c)
                    result.image.rgb[pixel * 3 + c] = kept[x] ? float(sum[size_t(x) * 3 + c] / double(kept[x])) : 0.0f;
                sppAov[pixel] = float(kept[x]);
                // The variance of the pixel's mean luminance, estimated as for
                // independent samples: s²/n (an upper bound for sobol and
                // stratified, whose means vary less); 0 below two samples.
                const double n = double(kept[x]);
                varianceAov[pixel] =
                    kept[x] > 1 ? float(std::max(0.0, (sumY2[x] - sumY[x] * sumY[x] / n) / (n - 1.0)) / n) : 0.0f;
                weightAov[pixel] = kept[x] ? 1.0f : 0.0f;
            }
            if (rowNonFinite) {
                std::lock_guard<std::mutex> lock(nonFiniteMutex);
                nonFinite += rowNonFinite;
                firstNonFinite = std::min(firstNonFinite, rowFirst);
            }
            size_t done = rowsDone.fetch_add(1) + 1;
            if (s.progress) s.progress(double(done) / double(H));
        }
    }, 1);

    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.stats.set("D", D);
    result.stats.set("NT", double(W) * H * spp);
    result.stats.set("nonfinite", double(nonFinite));
    if (nonFinite) {
        result.stats.set("nonfinite_first_x", double((firstNonFinite % rowSamples) / uint64_t(spp)));
        result.stats.set("nonfinite_first_y", double(firstNonFinite / rowSamples));
    }
    result.stats.addStage("sample+trace+film", seconds);
    result.stats.peakBytes = (batch * (D * sizeof(float) + sizeof(SampleValue)) + size_t(W) * 28) *
                                 size_t(hardwareThreads()) +
                             result.image.rgb.size() * sizeof(float) * 3;
    return result;
}

}  // namespace kdar
