// crosscheck.cpp — see crosscheck.h.
#include "crosscheck/crosscheck.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "kdar/error.h"
#include "tracer/gpu_scene.h"  // shader::rngFloat (shader_kernels.h includes rng.h)
#include "tracer/scene_integrand.h"

namespace kdar {

namespace {

std::uint32_t bitsOf(float f) {
    std::uint32_t b;
    std::memcpy(&b, &f, sizeof b);
    return b;
}

// Monotone map of float bits onto integers: -0 and +0 both 0.
std::int64_t orderedKey(float f) {
    std::uint32_t b = bitsOf(f);
    return (b & 0x80000000u) ? -std::int64_t(b & 0x7FFFFFFFu) : std::int64_t(b);
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::vector<float> randomSamplerPoints(const RenderSpace& space, int width, int height, int spp, std::uint32_t seed,
                                       std::size_t maxSamples) {
    if (width <= 0 || height <= 0) throw Error(fmt::format("resolution {}x{} is not positive", width, height));
    if (spp <= 0) throw Error(fmt::format("spp {} must be at least 1", spp));
    const int D = space.D();
    const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
    std::size_t total = std::size_t(width) * std::size_t(height) * std::size_t(spp);
    if (maxSamples > 0 && maxSamples < total) total = maxSamples;
    std::vector<float> points(total * std::size_t(D));
    for (std::size_t i = 0; i < total; ++i) {
        const std::uint32_t pixel = std::uint32_t(i / std::size_t(spp));
        const std::uint32_t j = std::uint32_t(i % std::size_t(spp));
        const std::uint32_t x = pixel % std::uint32_t(width), y = pixel / std::uint32_t(width);
        float* p = &points[i * std::size_t(D)];
        for (int d = 0; d < D; ++d) p[d] = shader::rngFloat(seed, pixel, j, RNG_SAMPLE_DIM + std::uint32_t(d));
        p[ix] = (float(x) + p[ix]) / float(width);
        p[iy] = (float(y) + p[iy]) / float(height);
    }
    return points;
}

std::uint64_t ulpDistance(float a, float b) {
    std::int64_t d = orderedKey(a) - orderedKey(b);
    return std::uint64_t(d < 0 ? -d : d);
}

const char* sampleFieldName(int field) {
    static const char* names[6] = {"r", "g", "b", "depth", "vx", "vy"};
    return field >= 0 && field < 6 ? names[field] : "?";
}

float sampleField(const SampleValue& v, int field) {
    switch (field) {
        case 0: case 1: case 2: return v.rgb[field];
        case 3: return v.depth;
        case 4: return v.velocity[0];
        case 5: return v.velocity[1];
    }
    return 0.0f;
}

CrosscheckReport compareSampleValues(const RenderSpace& space, const float* points, const SampleValue* cpu,
                                     const SampleValue* gpu, std::size_t count, int width, int height, int spp) {
    CrosscheckReport r;
    r.D = space.D();
    r.dims = space.dims;
    r.samples = count;
    const int ix = space.indexOf(Dim::X), iy = space.indexOf(Dim::Y);
    for (std::size_t i = 0; i < count; ++i) {
        if (std::isfinite(cpu[i].depth)) ++r.hits;
        bool differs = false;
        for (int f = 0; f < 6; ++f) {
            const float a = sampleField(cpu[i], f), b = sampleField(gpu[i], f);
            if (bitsOf(a) == bitsOf(b)) continue;
            const std::uint64_t ulp = ulpDistance(a, b);
            if (ulp > r.maxUlp) r.maxUlp = ulp;
            if (!differs && r.differing == 0) {
                r.firstIndex = i;
                r.firstField = f;
                r.cpuValue = a;
                r.gpuValue = b;
                r.firstUlp = ulp;
                const float* p = points + i * std::size_t(r.D);
                r.firstCoords.assign(p, p + r.D);
                if (spp > 0) {
                    const std::size_t pixel = i / std::size_t(spp);
                    r.pixelX = int(pixel % std::size_t(width));
                    r.pixelY = int(pixel / std::size_t(width));
                } else {
                    r.pixelX = int(std::floor(double(p[ix]) * width));
                    r.pixelY = int(std::floor(double(p[iy]) * height));
                }
            }
            differs = true;
        }
        if (differs) ++r.differing;
    }
    return r;
}

CrosscheckReport crosscheckPoints(const Scene& scene, const RenderSpace& space, int width, int height,
                                  std::uint32_t seed, const std::vector<float>& points, int spp,
                                  vk::VulkanContext& ctx) {
    const std::size_t D = std::size_t(space.D());
    if (points.size() % D != 0) throw Error("crosscheck: the point count is not a multiple of D");
    const std::size_t n = points.size() / D;
    std::unique_ptr<Integrand> cpu = makeSceneIntegrand(scene, space, TracerKind::Shared, width, height, seed);
    VulkanTracePath gpu(ctx, buildGpuScene(scene, space, width, height, seed));

    std::vector<SampleValue> a(n), b(n);
    if (n > 0) gpu.evaluate(points.data(), std::min<std::size_t>(n, 64), b.data());  // warm-up, untimed
    const VulkanTraceStats warm = gpu.stats();
    auto t0 = std::chrono::steady_clock::now();
    cpu->evaluate(points.data(), n, a.data());
    const double cpuSeconds = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    gpu.evaluate(points.data(), n, b.data());
    const double gpuSeconds = secondsSince(t0);

    CrosscheckReport r = compareSampleValues(space, points.data(), a.data(), b.data(), n, width, height, spp);
    r.device = gpu.deviceName();
    r.cpuSeconds = cpuSeconds;
    r.gpuSeconds = gpuSeconds;
    r.gpuStages = gpu.stats();
    r.gpuStages.samples -= warm.samples;
    r.gpuStages.batches -= warm.batches;
    r.gpuStages.uploadMs -= warm.uploadMs;
    r.gpuStages.traceMs -= warm.traceMs;
    r.gpuStages.submitMs -= warm.submitMs;
    r.gpuStages.downloadMs -= warm.downloadMs;
    return r;
}

CrosscheckReport crosscheckTrace(const Scene& scene, const RenderSpace& space, const CrosscheckOptions& o,
                                 vk::VulkanContext& ctx) {
    std::vector<float> points = randomSamplerPoints(space, o.width, o.height, o.spp, o.seed, o.maxSamples);
    return crosscheckPoints(scene, space, o.width, o.height, o.seed, points, o.spp, ctx);
}

std::string formatCrosscheck(const CrosscheckReport& r) {
    std::string dims;
    for (Dim d : r.dims) dims += std::string(dims.empty() ? "" : " ") + dimName(d);
    auto rate = [](std::size_t n, double s) { return s > 0.0 ? double(n) / s : 0.0; };
    std::string out = fmt::format("stage {}: {} samples ({} hit geometry), D = {} ({}), C++ shared tracer vs {}\n",
                                  r.stage, r.samples, r.hits, r.D, dims, r.device);
    out += fmt::format("  C++ shared tracer (1 thread) {:.3f} s = {:.0f} samples/s; Vulkan {:.3f} s = {:.0f} "
                       "samples/s\n",
                       r.cpuSeconds, rate(r.samples, r.cpuSeconds), r.gpuSeconds, rate(r.samples, r.gpuSeconds));
    const VulkanTraceStats& g = r.gpuStages;
    out += fmt::format("  Vulkan stages: {} batch(es), upload {:.2f} ms, trace {:.2f} ms (GPU timestamps), "
                       "submit+wait {:.2f} ms, download {:.2f} ms\n",
                       g.batches, g.uploadMs, g.traceMs, g.submitMs, g.downloadMs);
    if (r.identical()) {
        out += fmt::format("bit-identical: {} samples, every field (r g b depth vx vy)\n", r.samples);
        return out;
    }
    std::string coords;
    for (std::size_t d = 0; d < r.firstCoords.size(); ++d)
        coords += fmt::format("{}{}={:.9g} (0x{:08X})", d ? ", " : "", dimName(r.dims[d]), r.firstCoords[d],
                              bitsOf(r.firstCoords[d]));
    out += fmt::format("NOT bit-identical at stage {}\n", r.stage);
    out += fmt::format("  first differing sample {} (pixel {}, {}): {}\n", r.firstIndex, r.pixelX, r.pixelY, coords);
    out += fmt::format("  field {}: C++ 0x{:08X} ({:.9g}) vs Vulkan 0x{:08X} ({:.9g}), {} ULP apart\n",
                       sampleFieldName(r.firstField), bitsOf(r.cpuValue), r.cpuValue, bitsOf(r.gpuValue),
                       r.gpuValue, r.firstUlp);
    out += fmt::format("  {} of {} samples differ; max ULP distance {}\n", r.differing, r.samples, r.maxUlp);
    return out;
}

}  // namespace kdar
