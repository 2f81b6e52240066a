// random_sampler.cpp — independent uniform samples with a box filter: the
// baseline and the reference renderer (issue "Foundation", item 6).
//
// Pixel p takes samples j = 0..spp-1; coordinate d of sample j is
// rngFloat(seed, p, j, RNG_SAMPLE_DIM + d), with x, y offset into the pixel.
// Each pixel is evaluated and summed by one worker in sample order, so the
// image is bitwise the same for any thread count.
#include <atomic>
#include <chrono>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "cpu_reference/glsl_shim.h"
#include "cpu_reference/parallel.h"
#include "kdar/error.h"
#include "kdar/sampler.h"

namespace kdar {
namespace shader {
using namespace kdar::glsl;
#include "shaders/rng.h"
}  // namespace shader

RenderResult renderRandom(const Integrand& f, const SamplerSettings& s) {
    if (s.width <= 0 || s.height <= 0) throw Error("random sampler: resolution must be positive");
    if (s.spp <= 0) throw Error("random sampler: spp must be at least 1");
    const auto start = std::chrono::steady_clock::now();
    const RenderSpace& space = f.space();
    const int D = space.D();
    const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
    const int W = s.width, H = s.height, spp = s.spp;

    RenderResult result;
    result.image = Image(W, H);
    std::vector<float>& sppAov = result.image.aov("spp");
    std::vector<float>& weightAov = result.image.aov("weight");
    WorkerLimit limit(s.threads);
    std::atomic<size_t> rowsDone{0};

    // One image row per task: its points are generated, evaluated as one batch
    // (as a trace dispatch would), and reduced per pixel in sample order.
    parallelFor(size_t(H), [&](size_t rowBegin, size_t rowEnd) {
        std::vector<float> points(size_t(W) * spp * D);
        std::vector<SampleValue> values(size_t(W) * spp);
        for (size_t y = rowBegin; y < rowEnd; ++y) {
            for (int x = 0; x < W; ++x) {
                uint32_t pixel = uint32_t(y * W + x);
                for (int j = 0; j < spp; ++j) {
                    float* p = &points[(size_t(x) * spp + j) * D];
                    for (int d = 0; d < D; ++d)
                        p[d] = shader::rngFloat(s.seed, pixel, uint32_t(j), RNG_SAMPLE_DIM + uint32_t(d));
                    // Map the pixel-relative offset into [0,1) image coordinates.
                    // (x + u) / W rounds below 1 for u < 1 with W < 2^24.
                    p[ix] = (float(x) + p[ix]) / float(W);
                    p[iy] = (float(y) + p[iy]) / float(H);
                }
            }
            f.evaluate(points.data(), values.size(), values.data());
            // A sampler without noise removal cannot hide a broken integrand:
            // name the first non-finite sample instead of writing a NaN image.
            for (size_t i = 0; i < values.size(); ++i)
                for (float c : values[i].rgb)
                    if (!std::isfinite(c))
                        throw Error(fmt::format(
                            "integrand returned non-finite radiance {} at pixel ({}, {}), sample {}",
                            c, i / spp, y, i % spp));
            for (int x = 0; x < W; ++x) {
                float sum[3] = {0.0f, 0.0f, 0.0f};
                for (int j = 0; j < spp; ++j)
                    for (int c = 0; c < 3; ++c) sum[c] += values[size_t(x) * spp + j].rgb[c];
                size_t pixel = y * W + x;
                for (int c = 0; c < 3; ++c) result.image.rgb[pixel * 3 + c] = sum[c] / float(spp);
                sppAov[pixel] = float(spp);
                weightAov[pixel] = 1.0f;
            }
            size_t done = rowsDone.fetch_add(1) + 1;
            if (s.progress) s.progress(double(done) / double(H));
        }
    }, 1);

    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.stats.set("D", D);
    result.stats.set("NT", double(W) * H * spp);
    result.stats.addStage("sample+trace+film", seconds);
    result.stats.peakBytes = size_t(W) * spp * (D * sizeof(float) + sizeof(SampleValue)) *
                             size_t(hardwareThreads()) + result.image.rgb.size() * sizeof(float) * 3;
    return result;
}

}  // namespace kdar
