// render_job.cpp — the one path from a scene file to a rendered image.
#include "kdar/render_job.h"

#include <chrono>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"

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

    // The Vulkan path arrives with the Vulkan issue; until then every device
    // request is served by the CPU reference, and a named Vulkan device is an error.
    if (job.device == DeviceChoice::Gpu || job.device == DeviceChoice::Lavapipe)
        throw Error(fmt::format("--device {}: the Vulkan render path is not built in this version; "
                                "use --device cpu (or auto)", deviceName(job.device)));
    out.deviceUsed = "cpu";
    if (job.device == DeviceChoice::Auto)
        out.notice = "device auto: rendering on the CPU reference path";

    t0 = std::chrono::steady_clock::now();
    auto integrand = makeSceneIntegrand(scene, out.space,
                                        job.tracer == TracerChoice::Shared ? TracerKind::Shared
                                                                           : TracerKind::Embree,
                                        settings.width, settings.height, settings.seed);
    double buildSeconds = secondsSince(t0);

    out.result = job.sampler == SamplerKind::KdTree ? renderKdTree(*integrand, settings)
                                                    : renderRandom(*integrand, settings);
    // Loading and acceleration-structure time lead the sampler's own stages.
    auto& stages = out.result.stats.stageSeconds;
    stages.insert(stages.begin(), {{"load", loadSeconds}, {"accel", buildSeconds}});
    return out;
}

}  // namespace kdar
