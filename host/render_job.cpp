// render_job.cpp — the one path from a scene file to a rendered image.
#include "kdar/render_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <sys/resource.h>
#include <unistd.h>

#include <fmt/format.h>

#include "film/color_matrix.h"
#include "job_settings.h"
#include "multi_device.h"
#include "kdar/bytes.h"
#include "kdar/error.h"
#include "kdar/limits.h"
#include "kdar/subspace_exchange.h"
#include "kdar/wave_backend.h"
#include "sampler/kd_config.h"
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

const char* samplerName(SamplerKind k) {
    switch (k) {
        case SamplerKind::KdTree: return "kdtree";
        case SamplerKind::Random: return "random";
        case SamplerKind::Sobol: return "sobol";
        case SamplerKind::Stratified: return "stratified";
        case SamplerKind::Mitchell: return "mitchell";
        case SamplerKind::Mdas: return "mdas";
    }
    return "?";
}

const char* deviceName(DeviceChoice d) {
    switch (d) {
        case DeviceChoice::Auto: return "auto";
        case DeviceChoice::Gpu: return "gpu";
        case DeviceChoice::Lavapipe: return "lavapipe";
        case DeviceChoice::Cpu: return "cpu";
    }
    return "?";
}

std::optional<SamplerKind> samplerKindByName(const std::string& name) {
    for (SamplerKind k : {SamplerKind::KdTree, SamplerKind::Random, SamplerKind::Sobol, SamplerKind::Stratified,
                          SamplerKind::Mitchell, SamplerKind::Mdas})
        if (name == samplerName(k)) return k;
    return std::nullopt;
}

DeviceChoice deviceByName(const std::string& name) {
    for (DeviceChoice d : {DeviceChoice::Gpu, DeviceChoice::Lavapipe, DeviceChoice::Cpu})
        if (name == deviceName(d)) return d;
    return DeviceChoice::Auto;
}

SamplerSettings resolveSettings(const RenderJob& job, const Scene& scene) {
    SamplerSettings settings = job.settings;
    settings.width = job.width.value_or(scene.film.renderWidth());
    settings.height = job.height.value_or(scene.film.renderHeight());
    settings.spp = job.spp.value_or(scene.samplesPerPixel);
    const char* from = job.width ? "--res" : "the scene's Film";
    if (settings.width <= 0 || settings.height <= 0)
        throw Error(fmt::format("{}: resolution {}x{} is not positive", from, settings.width, settings.height));
    if (settings.width > kMaxImageSide || settings.height > kMaxImageSide ||
        (long long)settings.width * settings.height > kMaxImagePixels)
        throw Error(fmt::format("{}: resolution {}x{}: at most {} pixels a side and {} pixels in all (2^28) are "
                                "supported",
                                from, settings.width, settings.height, kMaxImageSide, kMaxImagePixels));
    if (settings.spp <= 0) throw Error(fmt::format("spp {} must be at least 1", settings.spp));
    settings.lensRadius = scene.camera.lensRadius;
    settings.focalDistance = scene.camera.focalDistance;
    // The camera's image plane (z = 1) spans ±tan(fov/2)·aspect along the longer axis
    // (fov is of the shorter axis, as in pbrt; tracer/gpu_scene.cpp).
    const double aspect = double(settings.width) / double(settings.height);
    const double tanHalf = std::tan(double(scene.camera.fovDegrees) * 0.5 * 3.14159265358979323846 / 180.0);
    settings.pixelsPerTangent = float(double(settings.width) / (2.0 * tanHalf * std::max(aspect, 1.0)));
    // F_dep's circle of confusion, lens · |1/focal − 1/depth| · pixels per tangent, is
    // a perspective lens's; an orthographic lens's grows as |1 − depth/focal|: no F_dep.
    if (scene.camera.orthographic) settings.pixelsPerTangent = 0.0f;
    return settings;
}

void checkMemoryEstimate(const SamplerSettings& s, std::uint64_t availableBytes) {
    const std::uint64_t film = std::uint64_t(s.width) * std::uint64_t(s.height) * kFilmBytesPerPixel;
    const std::uint64_t need = film + s.memBytes;
    if (need <= availableBytes) return;
    const double GiB = double(1 << 30);
    throw Error(fmt::format("{}x{} needs about {:.1f} GiB ({:.1f} GiB of film at {} B per pixel, plus --mem {:.2f} GiB "
                            "for samples), more than the {:.1f} GiB this machine can give",
                            s.width, s.height, double(need) / GiB, double(film) / GiB, kFilmBytesPerPixel,
                            double(s.memBytes) / GiB, double(availableBytes) / GiB));
}

std::uint64_t availableMemoryBytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    std::uint64_t bytes = pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : UINT64_MAX;
    struct rlimit lim {};
    if (::getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
        bytes = std::min<std::uint64_t>(bytes, lim.rlim_cur);
    return bytes;
}

int sppForTimeBudget(double budgetSeconds, double elapsedSeconds, double pilotSeconds, int pilotSpp, double margin,
                     double nLogNPixels) {
    const double perSpp = std::max(pilotSeconds, 1e-9) / double(std::max(pilotSpp, 1));
    const double linear = std::clamp((budgetSeconds - elapsedSeconds) * margin / perSpp, 1.0, 2147483647.0);
    double spp = linear;
    if (nLogNPixels >= 1.0) {
        // Fixed point of s = S·log2(2P)/log2(s·P): s·log2(sP) is increasing, so
        // the iteration from S decreases to it (a few steps to an integer).
        const double ref = std::log2(2.0 * nLogNPixels);
        for (int i = 0; i < 32; ++i) spp = linear * ref / std::log2(std::max(spp, 1.0) * nLogNPixels + 1.0);
        spp = std::min(spp, linear);
    }
    return int(std::clamp(std::floor(spp), 1.0, 2147483647.0));
}

RenderOutcome renderScene(const RenderJob& job) {
    RenderOutcome out;
    const auto jobStart = std::chrono::steady_clock::now();
    if (job.timeBudgetSeconds && job.spp)
        throw Error("--time-budget and --spp both set the sample count: give one of them");
    if (job.timeBudgetSeconds && !(*job.timeBudgetSeconds > 0.0 && *job.timeBudgetSeconds <= 1e7))
        throw Error(fmt::format("--time-budget {}: must be a number of seconds in (0, 1e7]", *job.timeBudgetSeconds));
    if (job.exchange && job.sampler != SamplerKind::KdTree)
        throw Error(fmt::format("--sampler {} under mpirun: only the kd-tree sampler's subspaces are spread over "
                                "ranks; run it as one process",
                                samplerName(job.sampler)));
    if (job.exchange && job.timeBudgetSeconds)
        throw Error("--time-budget under mpirun: the ranks would time their pilots apart and may choose different spp; "
                    "give --spp");
    auto t0 = std::chrono::steady_clock::now();
    Scene scene = loadScene(job.scenePath, LoadOptions{job.strict});
    double loadSeconds = secondsSince(t0);
    if (job.onSceneLoaded) job.onSceneLoaded(scene.film.filename);

    const SamplerSettings settings = resolveSettings(job, scene);
    checkMemoryEstimate(settings, availableMemoryBytes());

    out.space = deriveRenderSpace(scene);
    out.approximations = scene.approximations;
    out.triangles = scene.triangleCount();
    out.maxDepth = scene.maxDepth;
    if (scene.integratorName.empty()) out.integratorNote = noIntegratorNote();
    if (job.sampler == SamplerKind::Mdas && scene.maxDepth > 1)
        out.warnings.push_back(fmt::format(
            "--sampler mdas with path tracing (maxdepth {}): the later bounces are noise outside its tree and its box "
            "reconstruction is biased by them (about -17 % of the energy in a closed room at maxdepth 100, not "
            "converging with spp: docs/baselines.md)",
            scene.maxDepth));
    out.outputHint = scene.film.filename;

    // Device choice (docs/vulkan.md): gpu and lavapipe must exist (else an error
    // naming what was found); auto takes a Vulkan GPU, else the CPU reference with
    // a one-line notice: lavapipe is the correctness device, used only when named
    // (it has the CPU's cores and runs the kd kernels several times slower). On a Vulkan device the random sampler traces every
    // sample there; the kd-tree sampler runs stage 1 on the CPU (shared tracer,
    // bit-identical to the trace kernel) and stage 2 + reconstruction there.
    // The accuracy shadow (SamplerSettings::accuracyShadow) watches the kd-tree
    // kernels on the CPU reference: another sampler has none, a Vulkan device runs
    // them where it cannot look, and auto means the CPU then.
    DeviceChoice deviceChoice = job.device;
    if (settings.accuracyShadow) {
        if (job.sampler != SamplerKind::KdTree)
            throw Error(fmt::format("--accuracy-shadow checks the kd-tree sampler's kernels; --sampler {} has none",
                                    samplerName(job.sampler)));
        if (job.device == DeviceChoice::Gpu || job.device == DeviceChoice::Lavapipe)
            throw Error(fmt::format("--accuracy-shadow runs on the CPU reference only (it recomputes each stage of "
                                    "its loops in double); --device {} runs the kernels on Vulkan: use --device cpu",
                                    deviceName(job.device)));
        if (job.device == DeviceChoice::Auto) {
            deviceChoice = DeviceChoice::Cpu;
            out.notice = "device auto: the accuracy shadow runs on the CPU reference";
        }
    }
    t0 = std::chrono::steady_clock::now();
    std::unique_ptr<VulkanRenderDevice> device;
    std::optional<DeviceSet> devices;  // several: multi_device.h
    if (job.devices.size() > 1) {
        const char* why = job.sampler != SamplerKind::KdTree ? "only the kd-tree sampler's subspaces are spread over devices"
                          : job.exchange                     ? "under mpirun each rank has one device"
                          : job.timeBudgetSeconds            ? "--time-budget's pilots run on one device: give --spp"
                          : settings.accuracyShadow          ? "the accuracy shadow runs on the CPU reference"
                                                             : nullptr;
        if (why) throw Error(fmt::format("--device with {} devices: {}", job.devices.size(), why));
    }
    if (!job.devices.empty()) {
        devices = openDevices(scene, out.space, settings, job.devices);
        if (devices->devices.size() == 1) {  // `all` with one GPU, or gpu:N: a plain one-device render
            device = std::move(devices->devices[0]);
            devices.reset();
        }
    } else if (deviceChoice != DeviceChoice::Cpu) {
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
    if (devices) {
        out.deviceUsed = devices->names;
    } else if (device) {
        out.deviceUsed = device->context().info().name;
    } else {
        out.deviceUsed = "cpu";
        cpuIntegrand = makeSceneIntegrand(scene, out.space,
                                          job.tracer == TracerChoice::Shared ? TracerKind::Shared : TracerKind::Embree,
                                          settings.width, settings.height, settings.seed);
    }
    double buildSeconds = secondsSince(t0);
    if (job.exchange) job.exchange->setDevice(out.deviceUsed);
    std::unique_ptr<CpuWaveBackend> cpuBackend;
    if (job.exchange && !device) cpuBackend = std::make_unique<CpuWaveBackend>(*cpuIntegrand);

    auto sample = [&](const SamplerSettings& st) {
        if (devices) return renderKdTreeOnDevices(*devices, st);
        if (job.sampler == SamplerKind::KdTree && job.exchange)
            return device ? renderKdTree(device->stage1Integrand(), st, device->waveBackend(), *job.exchange)
                          : renderKdTree(*cpuIntegrand, st, *cpuBackend, *job.exchange);
        if (job.sampler == SamplerKind::KdTree)
            return device ? renderKdTree(device->stage1Integrand(), st, device->waveBackend())
                          : renderKdTree(*cpuIntegrand, st);
        // the pixel samplers: points on the host, traced by the device's trace kernel or the CPU tracer
        return samplerByName(samplerName(job.sampler))(device ? device->traceIntegrand() : *cpuIntegrand, st);
    };
    SamplerSettings chosen = settings;
    double pilotSeconds = 0.0;
    int pilotSpp = 0;
    int pilotFits = 0;        // the most spp a pilot rendered within --mem
    double overBudgetBy = 0.0;  // > 0: loading, building and the pilots took this long, beyond the budget
    if (job.timeBudgetSeconds) {
        // Two pilots of the same sampler on the whole image, at 1 and 3 spp: the
        // difference is the cost of 2 spp without the fixed cost of a render
        // (thread start-up, first touch of the film, cold caches), which made a
        // single 1-spp pilot overestimate the cost per spp twofold
        // (bench/time_budget.sh). Then the spp that cost leaves room for.
        auto timed = [&](int spp) {
            SamplerSettings pilot = settings;
            pilot.spp = spp;
            pilot.progress = nullptr;
            pilot.findEnoughMem = false;  // a pilot that does not fit is retried below, its message unread
            const auto tp = std::chrono::steady_clock::now();
            (void)sample(pilot);
            return secondsSince(tp);
        };
        // Pilots of a few milliseconds are at the mercy of one scheduling hiccup:
        // k grows ×4 (up to 64) until the 3k-spp pilot takes 3 % of the budget.
        // The kd-tree's pilots start at 2 spp: at 1 spp it stores its stage-2
        // samples (from 2 on they go straight to their pixels), so a 1-spp pilot
        // can need more --mem than the render it times.
        double one = 0.0, three = 0.0;
        int k = job.sampler == SamplerKind::KdTree && sampler::directStage2AtTwoSpp(settings) ? 2 : 1;
        for (;;) {
            try {
                one = timed(k);
                three = timed(3 * k);
                pilotFits = 3 * k;
            } catch (const MemoryBudgetError&) {
                // A few spp can need more --mem than more do (fewer stage-1
                // samples, so fewer and larger subspaces, whose per-pixel strata
                // dominate): the pilots go on at more spp.
                if (k >= 64) throw;
                k *= 4;
                continue;
            }
            if (three >= 0.03 * *job.timeBudgetSeconds || k >= 64) break;  // (k = 2 · 4^n for the kd-tree: up to 128)
            k *= 4;
        }
        // A difference lost in timer noise (tiny images) falls back to the
        // 3k-spp pilot's own rate, which includes the fixed cost: fewer spp, never
        // the 2^31 a zero difference would give.
        const bool resolved = three - one > 0.25 * three;
        pilotSpp = resolved ? 2 * k : 3 * k;
        pilotSeconds = resolved ? three - one : three;
        // The kd-tree's cost per sample grows with log N where its darts go into
        // the tree (tree depth): its spp solves s·log2(s·P) = S·log2(2·P) for the
        // linear estimate S at P pixels. Direct darts (the default: one generation,
        // density, no kNN; docs/sampler.md) cost the same at any N: linear
        // (measured: 16 → 64 spp took 4.0× at 320×240 and at 640×480).
        const bool nLogN = job.sampler == SamplerKind::KdTree && !sampler::directStage2AtTwoSpp(settings);
        const double pixels = double(settings.width) * settings.height;
        const double spent = secondsSince(jobStart);
        chosen.spp = sppForTimeBudget(*job.timeBudgetSeconds, spent, pilotSeconds, pilotSpp, 0.9, nLogN ? pixels : 0.0);
        if (spent + pilotSeconds / pilotSpp > *job.timeBudgetSeconds) overBudgetBy = spent;
        checkMemoryEstimate(chosen, availableMemoryBytes());
    }
    bool reduced = false, raised = false;
    // This loop changes the spp on a MemoryBudgetError and reads no message: the
    // plan need not search for a budget that is enough.
    if (job.timeBudgetSeconds) chosen.findEnoughMem = false;
    for (;;) {
        try {
            out.result = sample(chosen);
            break;
        } catch (const MemoryBudgetError&) {
            // The budget's spp does not fit --mem: half as many, said in a warning.
            // Fewer spp can need more memory, not less (the kd-tree: fewer
            // stage-1 samples, larger subspaces; at 1 spp it stores its darts):
            // then the spp of the largest pilot, which did fit.
            if (!job.timeBudgetSeconds || raised) throw;
            if (chosen.spp > 1) {
                chosen.spp = std::max(1, chosen.spp / 2);
                reduced = true;
            } else if (pilotFits > 1) {
                chosen.spp = pilotFits;
                reduced = false;
                raised = true;
            } else {
                throw;
            }
        }
    }
    out.settings = chosen;
    if (overBudgetBy > 0.0)
        out.warnings.push_back(fmt::format("--time-budget {:g} s: loading, building and the pilots took {:.3f} s, "
                                           "so the budget cannot be met; rendered {} spp",
                                           *job.timeBudgetSeconds, overBudgetBy, chosen.spp));
    if (reduced)
        out.warnings.push_back(fmt::format("--time-budget: spp reduced to {} to fit --mem {} (a larger --mem would "
                                           "use the whole budget)",
                                           chosen.spp, formatBytes(double(chosen.memBytes))));
    if (raised)
        out.warnings.push_back(fmt::format("--time-budget: spp raised to {}, a pilot's, beyond the budget: fewer did not "
                                           "fit --mem {} (a larger --mem would allow fewer)",
                                           chosen.spp, formatBytes(double(chosen.memBytes))));
    if (job.timeBudgetSeconds) {
        out.result.stats.set("time_budget_seconds", *job.timeBudgetSeconds);
        out.result.stats.set("pilot_spp", pilotSpp);
        out.result.stats.set("pilot_seconds", pilotSeconds);
    }
    // A sample of NaN or infinite radiance is a fault of the scene or a material:
    // both samplers remove it (never in the image); the user hears of it, and
    // --strict refuses the image.
    if (const double bad = out.result.stats.get("nonfinite"); bad > 0) {
        std::string where;
        if (out.result.stats.get("nonfinite_first_x", -1.0) >= 0.0)
            where = fmt::format(", the first at pixel ({}, {})", out.result.stats.get("nonfinite_first_x"),
                                out.result.stats.get("nonfinite_first_y"));
        const std::string what = fmt::format("{} of {} samples had non-finite radiance (NaN or Inf){}", bad,
                                             out.result.stats.get("NT"), where);
        if (job.strict) throw Error(what + "; --strict: no image written");
        out.warnings.push_back(what + " and were removed; --strict makes this an error");
    }
    // pbrt's film records sensor values and converts them to the output colour
    // space when it writes the image (RGBFilm's outputRGBFromSensorRGB): kdar's
    // samplers, like pbrt's film, work on the sensor's values, and the white
    // balance, a linear map, is applied to the finished image, on every device alike.
    if (scene.film.whiteBalanceKelvin > 0.0f) applyColorMatrix(out.result.image, scene.film.whiteBalance);
    // Loading and acceleration-structure time lead the sampler's own stages.
    auto& stages = out.result.stats.stageSeconds;
    stages.insert(stages.begin(), {{"load", loadSeconds}, {"accel", buildSeconds}});
    return out;
}

}  // namespace kdar
