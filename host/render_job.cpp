// render_job.cpp — the one path from a scene file to a rendered image.
#include "kdar/render_job.h"

#include <chrono>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"
#include "vk/context.h"
#include "vk_trace/vulkan_trace_path.h"

namespace kdar {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* samplerName(SamplerKind k) { return k == SamplerKind::KdTree ? "kdtree" : "random"; }

const char* deviceName(DeviceChoice d) {
    switch (d) {
        case DeviceChoice::Auto: return "auto";
        case DeviceChoice::Gpu: return "gpu";
        case DeviceChoice::Lavapipe: return "lavapipe";
        case DeviceChoice::Cpu: return "cpu";
    }
    return "?";
}

RenderOutcome renderScene(const RenderJob& job) {
    RenderOutcome out;
    auto t0 = std::chrono::steady_clock::now();
    Scene scene = loadScene(job.scenePath, LoadOptions{job.strict});
    double loadSeconds = secondsSince(t0);
    if (job.onSceneLoaded) job.onSceneLoaded(scene.film.filename);

    SamplerSettings settings = job.settings;
    settings.width = job.width.value_or(scene.film.width);
    settings.height = job.height.value_or(scene.film.height);
    settings.spp = job.spp.value_or(scene.samplesPerPixel);
    if (settings.width <= 0 || settings.height <= 0)
        throw Error(fmt::format("resolution {}x{} is not positive", settings.width, settings.height));
    if (settings.spp <= 0) throw Error(fmt::format("spp {} must be at least 1", settings.spp));
    settings.lensRadius = scene.camera.lensRadius;
    settings.focalDistance = scene.camera.focalDistance;

    out.space = deriveRenderSpace(scene);
    out.approximations = scene.approximations;
    out.triangles = scene.triangleCount();
    out.outputHint = scene.film.filename;

    // Device choice. On a Vulkan device kdar currently runs the trace kernel
    // (bit-identical to the CPU shared tracer: `kdar crosscheck`); the sampler's
    // own kernels run on the CPU reference. `auto` takes a real GPU when there
    // is one, else the CPU, where Embree outruns lavapipe's tracing several
    // times (docs/vulkan.md). A named device that is missing is an error.
    t0 = std::chrono::steady_clock::now();
    std::unique_ptr<Integrand> integrand;
    if (job.device != DeviceChoice::Cpu) {
        vk::DevicePreference pref = job.device == DeviceChoice::Lavapipe ? vk::DevicePreference::Lavapipe
                                                                         : vk::DevicePreference::Gpu;
        std::string why;
        integrand = makeVulkanIntegrand(scene, out.space, settings.width, settings.height, settings.seed, pref, &why);
        if (integrand) {
            out.deviceUsed = why.empty() ? std::string(deviceName(job.device)) : why;
        } else if (job.device == DeviceChoice::Auto) {
            out.notice = fmt::format("device auto: no Vulkan GPU ({}); rendering on the CPU", why);
        } else {
            throw Error(fmt::format("--device {}: {}", deviceName(job.device), why));
        }
    }
    if (!integrand) {
        out.deviceUsed = "cpu";
        integrand = makeSceneIntegrand(scene, out.space,
                                       job.tracer == TracerChoice::Shared ? TracerKind::Shared : TracerKind::Embree,
                                       settings.width, settings.height, settings.seed);
    }
    double buildSeconds = secondsSince(t0);

    out.result = job.sampler == SamplerKind::KdTree ? renderKdTree(*integrand, settings)
                                                    : renderRandom(*integrand, settings);
    // Loading and acceleration-structure time lead the sampler's own stages.
    auto& stages = out.result.stats.stageSeconds;
    stages.insert(stages.begin(), {{"load", loadSeconds}, {"accel", buildSeconds}});
    return out;
}

}  // namespace kdar
