// crosscheck.h — the trace stage on a Vulkan device against the C++ shared
// tracer (TracerKind::Shared), bitwise: every field of every SampleValue.
//
// Points are the random sampler's (host/sampler/random_sampler.cpp): pixel p
// takes samples j = 0..spp-1, coordinate d = rngFloat(seed, p, j,
// RNG_SAMPLE_DIM + d), x and y offset into the pixel. `kdar crosscheck` prints
// formatCrosscheck() of the report. DESIGN.md §5.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "kdar/integrand.h"
#include "kdar/render_space.h"
#include "scene/scene.h"
#include "vk/context.h"
#include "vk_trace/vulkan_trace_path.h"

namespace kdar {

struct CrosscheckOptions {
    int width = 40, height = 30, spp = 4;
    std::uint32_t seed = 0;
    std::size_t maxSamples = 0;  // 0: all width × height × spp
};

// The random sampler's points in pixel order (count × D floats); at most
// maxSamples samples (0: all).
std::vector<float> randomSamplerPoints(const RenderSpace& space, int width, int height, int spp, std::uint32_t seed,
                                       std::size_t maxSamples = 0);

// Distance in units in the last place between two floats (+0 and -0 are 0
// apart; a NaN is as far as its bit pattern says).
std::uint64_t ulpDistance(float a, float b);

const char* sampleFieldName(int field);  // 0..5: "r", "g", "b", "depth", "vx", "vy"
float sampleField(const SampleValue& v, int field);

struct CrosscheckReport {
    std::string stage = "trace";
    std::string device;          // the Vulkan device's name
    int D = 2;
    std::vector<Dim> dims;
    std::size_t samples = 0;
    std::size_t differing = 0;   // samples with at least one differing field
    std::size_t hits = 0;        // samples whose camera ray hit something (finite C++ depth)
    std::uint64_t maxUlp = 0;
    // First differing sample (valid when differing > 0).
    std::size_t firstIndex = 0;
    int pixelX = 0, pixelY = 0;
    std::vector<float> firstCoords;
    int firstField = 0;
    float cpuValue = 0.0f, gpuValue = 0.0f;
    std::uint64_t firstUlp = 0;
    // Throughput of one run each (seconds of evaluate()).
    // The Vulkan side is timed after a 64-sample warm-up (pipeline JIT, buffers).
    double cpuSeconds = 0.0, gpuSeconds = 0.0;
    VulkanTraceStats gpuStages;  // of the timed call

    bool identical() const { return differing == 0; }
};

// Compares cpu[i] with gpu[i] field by field, bitwise. pixel of sample i:
// i / spp in a width-wide image when spp > 0, else from its x, y coordinates.
CrosscheckReport compareSampleValues(const RenderSpace& space, const float* points, const SampleValue* cpu,
                                     const SampleValue* gpu, std::size_t count, int width, int height, int spp);

// Evaluates `points` with the C++ shared tracer (one thread) and with the trace
// kernel on ctx, and compares. spp as in compareSampleValues.
CrosscheckReport crosscheckPoints(const Scene& scene, const RenderSpace& space, int width, int height,
                                  std::uint32_t seed, const std::vector<float>& points, int spp,
                                  vk::VulkanContext& ctx);

// randomSamplerPoints + crosscheckPoints.
CrosscheckReport crosscheckTrace(const Scene& scene, const RenderSpace& space, const CrosscheckOptions& options,
                                 vk::VulkanContext& ctx);

// "bit-identical: N samples ..." or the first difference, counts and max ULP.
std::string formatCrosscheck(const CrosscheckReport& r);

}  // namespace kdar
