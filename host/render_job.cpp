// render_job.cpp — the one path from a scene file to a rendered image.
#include "kdar/render_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "job_settings.h"
#include "kdar/error.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"
#include "vk/context.h"
#include "vk_kdtree/vulkan_render_device.h"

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

SamplerSettings resolveSettings(const RenderJob& job, const Scene& scene) {
    SamplerSettings settings = job.settings;
    settings.width = job.width.value_or(scene.film.width);
    settings.height = job.height.value_or(scene.film.height);
    settings.spp = job.spp.value_or(scene.samplesPerPixel);
    if (settings.width <= 0 || settings.height <= 0)
        throw Error(fmt::format("resolution {}x{} is not positive", settings.width, settings.height));
    if (settings.spp <= 0) throw Error(fmt::format("spp {} must be at least 1", settings.spp));
    settings.lensRadius = scene.camera.lensRadius;
    settings.focalDistance = scene.camera.focalDistance;
    // The camera's image plane (z = 1) spans ±tan(fov/2)·aspect along the longer axis
    // (fov is of the shorter axis, as in pbrt; tracer/gpu_scene.cpp).
    const double aspect = double(settings.width) / double(settings.height);
    const double tanHalf = std::tan(double(scene.camera.fovDegrees) * 0.5 * 3.14159265358979323846 / 180.0);
    settings.pixelsPerTangent = float(double(settings.width) / (2.0 * tanHalf * std::max(aspect, 1.0)));
    return settings;
}

RenderOutcome renderScene(const RenderJob& job) {
    RenderOutcome out;
    auto t0 = std::chrono::steady_clock::now();
    Scene scene = loadScene(job.scenePath, LoadOptions{job.strict});
    double loadSeconds = secondsSince(t0);
    if (job.onSceneLoaded) job.onSceneLoaded(scene.film.filename);

    const SamplerSettings settings = resolveSettings(job, scene);

    out.space = deriveRenderSpace(scene);
    out.approximations = scene.approximations;
    out.triangles = scene.triangleCount();
    out.outputHint = scene.film.filename;

    // Device choice (docs/vulkan.md): gpu and lavapipe must exist (else an error
    // naming what was found); auto takes a Vulkan GPU, else the CPU reference with
    // a one-line notice: lavapipe is the correctness device, used only when named
    // (it has the CPU's cores and runs the kd kernels several times slower). On a Vulkan device the random sampler traces every
    // sample there; the kd-tree sampler runs stage 1 on the CPU (shared tracer,
    // bit-identical to the trace kernel) and stage 2 + reconstruction there.
    t0 = std::chrono::steady_clock::now();
    std::unique_ptr<VulkanRenderDevice> device;
    if (job.device != DeviceChoice::Cpu) {
        const vk::DevicePreference pref = job.device == DeviceChoice::Lavapipe ? vk::DevicePreference::Lavapipe
                                                                               : vk::DevicePreference::Gpu;
        std::string why;
        device = VulkanRenderDevice::create(scene, out.space, settings.width, settings.height, settings.seed, pref,
                                            &why);
        if (!device && job.device != DeviceChoice::Auto)
            throw Error(fmt::format("--device {}: {}", deviceName(job.device), why));
        if (!device)
            out.notice = fmt::format(
                "device auto: no Vulkan GPU ({}); rendering on the CPU (--device lavapipe runs the kernels on Mesa's "
                "software Vulkan)",
                why);
    }
    std::unique_ptr<Integrand> cpuIntegrand;
    if (device) {
        out.deviceUsed = device->context().info().name;
    } else {
        out.deviceUsed = "cpu";
        cpuIntegrand = makeSceneIntegrand(scene, out.space,
                                          job.tracer == TracerChoice::Shared ? TracerKind::Shared : TracerKind::Embree,
                                          settings.width, settings.height, settings.seed);
    }
    double buildSeconds = secondsSince(t0);

    out.settings = settings;
    if (job.sampler == SamplerKind::KdTree)
        out.result = device ? renderKdTree(device->stage1Integrand(), settings, device->waveBackend())
                            : renderKdTree(*cpuIntegrand, settings);
    else
        out.result = renderRandom(device ? device->traceIntegrand() : *cpuIntegrand, settings);
    // Loading and acceleration-structure time lead the sampler's own stages.
    auto& stages = out.result.stats.stageSeconds;
    stages.insert(stages.begin(), {{"load", loadSeconds}, {"accel", buildSeconds}});
    return out;
}

}  // namespace kdar
