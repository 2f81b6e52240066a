// cmd_bench.cpp — `kdar bench --devices [SCENE]`: how fast the kd-tree sampler
// renders one scene on the CPU reference and on a Vulkan device, side by side,
// in one run, at a few image sizes. `kdar bench --samplers [SCENE]`: what the
// kd-tree sampler costs next to the random sampler on the CPU (Embree), same
// scene, size, spp and threads: its own time per sample (its total minus the
// random sampler's, which is tracing, shading and film only) and its memory per
// sample. `kdar bench --grid`: cmd_bench_grid.cpp.
//
// What it measures, per size and device: wall time of renderKdTree (the whole
// sampler: stage 1, stage 2, reconstruction, splat — not scene loading or
// device setup), the sampler's own time per stage (RenderStats::stageSeconds),
// samples per second and the sampler's peak memory; on the Vulkan side also the
// GPU timestamps of the device stages; and the Vulkan/CPU ratio per stage.
// The CPU side uses the C++ shared tracer (TracerKind::Shared), because the
// Vulkan path equals `--device cpu --tracer shared` bit for bit: the command
// checks that the two images are bitwise identical, so the figures compare two
// implementations of the same computation, not two different renders.
//
// Why a benchmark and not a timed unit test: wall times depend on the machine,
// its load and the driver (lavapipe JITs every pipeline at its first dispatch),
// so no threshold would be right everywhere. The command reports figures for a
// person (or docs/benchmarks.md) to read; its exit code says only that it ran
// and that the images matched. tests/vulkan_bench_cli_test.cpp checks that it
// runs and reports, never how fast.
//
// Warm-up: before the timed render, each side renders the same size at 1 spp
// untimed on the same device, so that pipeline JIT, first-touch allocations and
// worker start-up are not counted (--no-warmup counts them).
#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/bench_grid.h"
#include "cli/bench_ranks.h"
#include "cli/checks.h"
#include "cli/commands.h"
#include "cli/job_options.h"
#include "cli/report.h"
#include "crosscheck/render_crosscheck.h"
#include "film/output_file.h"
#include "job_settings.h"
#include "kdar/error.h"
#include "kdar/render_job.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"
#include "vk/context.h"
#include "vk_kdtree/vulkan_render_device.h"

namespace kdar::cli {

namespace {

// The sampler stages of RenderStats::stageSeconds, in the order they run.
const char* const kStages[] = {"stage1", "stage2", "reconstruct", "splat"};
// The stages VulkanWaveBackend times with GPU timestamps.
const char* const kDeviceStages[] = {"rounds", "generations", "noise", "splat"};

struct BenchOptions {
    bool devices = false;
    bool samplers = false;
    bool grid = false;
    GridOptions gridOptions;
    bool ranks = false;
    RanksOptions ranksOptions;
    std::string scene;
    std::string sizes = "160x120,320x240";
    int spp = 0;
    std::uint32_t seed = 0;
    int threads = 0;
    std::string vulkanDevice = "lavapipe";
    std::string json;
    bool warmup = true;
    bool kernelTimes = false;  // --kernel-times: a timestamp pair around every kd kernel's dispatches
    // --devices, --samplers: the kd-tree's parameters, as `kdar render` takes
    // them (job_options.h addKdTreeOptions); kdOptions tells which were given.
    SamplerSettings kd;
    std::vector<CLI::Option*> kdOptions;
};

// The kd-tree options given on the command line, as typed ("--u0 16 --darts 64").
std::string givenKdOptions(const BenchOptions& o) {
    std::string s;
    for (const CLI::Option* opt : o.kdOptions) {
        if (opt->count() == 0) continue;
        s += (s.empty() ? "" : " ") + opt->get_name();
        if (opt->get_expected_min() > 0)  // a flag has no value to show
            for (const std::string& v : opt->results()) s += " " + v;
    }
    return s;
}

struct Size {
    int width = 0, height = 0;
};

// One timed render on one side.
struct SideRun {
    std::string label;  // "cpu", "lavapipe" or "gpu"
    double totalSeconds = 0.0;
    RenderResult result;
    std::map<std::string, double> deviceSeconds;  // Vulkan only: GPU timestamps per stage
    std::vector<std::uint32_t> invocations;       // Vulkan only: of each kd dispatch of the render
    std::map<std::string, double> kernelSeconds;  // Vulkan with --kernel-times: GPU time per kernel
    VulkanWaveBackend::TraceCounts trace;          // Vulkan only: the rounds' trace invocations
};

// Median and 10th percentile of the invocations per dispatch.
std::pair<std::uint32_t, std::uint32_t> medianAndP10(std::vector<std::uint32_t> v) {
    if (v.empty()) return {0, 0};
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    const std::uint32_t median = v[v.size() / 2];
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 10), v.end());
    return {median, v[v.size() / 10]};
}

struct SizeRun {
    Size size;
    SamplerSettings settings;
    SideRun cpu, vulkan;
    bool identical = false;
    std::string imageNote;  // "rgb + 4 AOVs" or where the images differ
};

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// "160x120,320x240" → sizes; kdar::Error naming the bad entry.
std::vector<Size> parseSizes(const std::string& text) {
    std::vector<Size> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        const auto [w, h] = parseResolution(trim(item), "--sizes " + text + ":");
        out.push_back(Size{w, h});
    }
    if (out.empty()) throw Error("--sizes: no size given (e.g. 160x120,320x240)");
    return out;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double stageSeconds(const RenderStats& st, const std::string& name) {
    for (const auto& [n, s] : st.stageSeconds)
        if (n == name) return s;
    return 0.0;
}

// The device the user asked for, made for one image size (the uploaded scene
// depends on it). kdar::Error naming --vulkan-device when there is none.
std::unique_ptr<VulkanRenderDevice> openDevice(const BenchOptions& o, const Scene& scene, const RenderSpace& space,
                                               const SamplerSettings& s) {
    const std::string& choice = o.vulkanDevice;
    std::string why;
    VulkanWaveOptions options;
    options.timeEachKernel = o.kernelTimes;
    std::unique_ptr<VulkanRenderDevice> device = VulkanRenderDevice::create(
        scene, space, s.width, s.height, s.seed, *vk::parseDevicePreference(choice), &why, options);
    if (!device)
        throw Error(fmt::format("bench --devices needs a Vulkan device (--vulkan-device {}): {}", choice, why));
    return device;
}

SamplerSettings settingsFor(const BenchOptions& o, const Scene& scene, Size size) {
    RenderJob job;
    job.settings = o.kd;
    job.width = size.width;
    job.height = size.height;
    if (o.spp > 0) job.spp = o.spp;
    job.settings.seed = o.seed;
    job.settings.threads = o.threads;
    return resolveSettings(job, scene);
}

SamplerSettings warmupSettings(SamplerSettings s) {
    s.spp = 1;
    return s;
}

SideRun runCpu(const BenchOptions& o, const Scene& scene, const RenderSpace& space, const SamplerSettings& s) {
    std::unique_ptr<Integrand> f = makeSceneIntegrand(scene, space, TracerKind::Shared, s.width, s.height, s.seed);
    if (o.warmup) (void)renderKdTree(*f, warmupSettings(s));
    SideRun r;
    r.label = "cpu";
    auto t0 = std::chrono::steady_clock::now();
    r.result = renderKdTree(*f, s);
    r.totalSeconds = secondsSince(t0);
    return r;
}

SideRun runVulkan(const BenchOptions& o, VulkanRenderDevice& device, const SamplerSettings& s) {
    VulkanWaveBackend& backend = device.waveBackend();
    if (o.warmup) (void)renderKdTree(device.stage1Integrand(), warmupSettings(s), backend);
    // deviceSeconds accumulates over the backend's life: keep only this render's.
    std::map<std::string, double> before;
    for (const char* st : kDeviceStages) before[st] = backend.deviceSeconds(st);
    const std::map<std::string, double> kernelsBefore = backend.kernelSeconds();
    const std::size_t dispatchesBefore = backend.dispatchInvocations().size();
    const VulkanWaveBackend::TraceCounts traceBefore = backend.traceCounts();
    SideRun r;
    r.label = device.context().info().isLavapipe() ? "lavapipe" : "gpu";
    auto t0 = std::chrono::steady_clock::now();
    r.result = renderKdTree(device.stage1Integrand(), s, backend);
    r.totalSeconds = secondsSince(t0);
    for (const char* st : kDeviceStages) r.deviceSeconds[st] = backend.deviceSeconds(st) - before[st];
    for (const auto& [kernel, sec] : backend.kernelSeconds()) {
        const auto it = kernelsBefore.find(kernel);
        r.kernelSeconds[kernel] = sec - (it == kernelsBefore.end() ? 0.0 : it->second);
    }
    const std::vector<std::uint32_t>& all = backend.dispatchInvocations();
    r.invocations.assign(all.begin() + std::ptrdiff_t(dispatchesBefore), all.end());
    const VulkanWaveBackend::TraceCounts traceAfter = backend.traceCounts();
    r.trace.listedDarts = traceAfter.listedDarts - traceBefore.listedDarts;
    r.trace.dispatches = traceAfter.dispatches - traceBefore.dispatches;
    return r;
}

// Bitwise comparison of RGB and every AOV (the crosscheck's); sets identical and imageNote.
void compareImages(SizeRun& run) {
    const Image& a = run.cpu.result.image;
    const Image& b = run.vulkan.result.image;
    std::optional<ImageDifference> d = firstImageDifference(a, b);
    run.identical = !d;
    run.imageNote = d ? fmt::format("{}: {} value(s) differ, first at pixel ({}, {}) channel {}: cpu {} vs vulkan {}",
                                    d->plane, d->differing, d->x, d->y, d->channel, d->cpu, d->gpu)
                      : fmt::format("rgb + {} AOVs", a.aovs.size());
}

std::string ratioText(double vulkan, double cpu) {
    return cpu > 0.0 ? fmt::format("{:.2f}x", vulkan / cpu) : std::string("-");
}

double samplesPerSecond(const SideRun& r) {
    return r.totalSeconds > 0.0 ? r.result.stats.get("samples") / r.totalSeconds : 0.0;
}

std::string tableHeader() {
    std::string h = fmt::format("{:<10} {:<9} {:>9}", "size", "device", "total s");
    for (const char* st : kStages) h += fmt::format(" {:>13}", std::string(st) + " s");
    return h + fmt::format(" {:>11} {:>12}", "Msamples/s", "sampler peak");
}

std::string tableRow(const std::string& size, const SideRun& r) {
    std::string row = fmt::format("{:<10} {:<9} {:>9.3f}", size, r.label, r.totalSeconds);
    for (const char* st : kStages) row += fmt::format(" {:>13.3f}", stageSeconds(r.result.stats, st));
    return row + fmt::format(" {:>11.3f} {:>12}", samplesPerSecond(r) * 1e-6,
                             formatBytes(double(r.result.stats.peakBytes)));
}

std::string ratioRow(const std::string& size, const SizeRun& run) {
    const std::string total = ratioText(run.vulkan.totalSeconds, run.cpu.totalSeconds);
    std::string row = fmt::format("{:<10} {:<9} {:>9}", size, "vk/cpu", total);
    for (const char* st : kStages)
        row += fmt::format(" {:>13}", ratioText(stageSeconds(run.vulkan.result.stats, st),
                                                stageSeconds(run.cpu.result.stats, st)));
    const std::string throughput = ratioText(samplesPerSecond(run.vulkan), samplesPerSecond(run.cpu));
    return row + fmt::format(" {:>11} {:>12}", throughput, "-");
}

void printSize(const SizeRun& run) {
    const std::string size = fmt::format("{}x{}", run.size.width, run.size.height);
    fmt::print("{}\n{}\n{}\n", tableRow(size, run.cpu), tableRow(size, run.vulkan), ratioRow(size, run));
    std::string dev;
    for (const char* st : kDeviceStages)
        dev += fmt::format("{}{} {:.3f} s", dev.empty() ? "" : ", ", st, run.vulkan.deviceSeconds.at(st));
    fmt::print("{:<10} {} GPU timestamps: {}\n", "", run.vulkan.label, dev);
    if (!run.vulkan.kernelSeconds.empty()) {
        std::vector<std::pair<double, std::string>> byTime;
        for (const auto& [kernel, sec] : run.vulkan.kernelSeconds)
            if (sec > 0.0) byTime.push_back({sec, kernel});  // 0: not run in this render (the warm-up's)
        std::sort(byTime.rbegin(), byTime.rend());
        std::string kernels;
        for (const auto& [sec, kernel] : byTime)
            kernels += fmt::format("{}{} {:.3f} s", kernels.empty() ? "" : ", ", kernel, sec);
        fmt::print("{:<10} per kernel: {}\n", "", kernels);
    }
    const auto [median, p10] = medianAndP10(run.vulkan.invocations);
    const VulkanWaveBackend::TraceCounts& tc = run.vulkan.trace;
    fmt::print("{:<10} {} kd dispatches, invocations per dispatch: median {}, p10 {}; and {} indirect "
               "trace dispatches (a one-try throw's as many) over {} listed darts, mean {:.0f}\n",
               "", run.vulkan.invocations.size(), median, p10, tc.dispatches, tc.listedDarts,
               tc.dispatches ? double(tc.listedDarts) / double(tc.dispatches) : 0.0);
    fmt::print("{:<10} {:.0f} samples, image: {}\n", "", run.cpu.result.stats.get("samples"),
               run.identical ? "bit-identical (" + run.imageNote + ")" : "DIFFERENT: " + run.imageNote);
    std::fflush(stdout);
}

nlohmann::json sideJson(const SideRun& r) {
    nlohmann::json j;
    j["device"] = r.label;
    j["seconds_total"] = r.totalSeconds;
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, sec] : r.result.stats.stageSeconds) stages[name] = sec;
    j["seconds"] = stages;
    j["samples"] = r.result.stats.get("samples");
    j["rounds"] = r.result.stats.get("rounds");
    j["samples_per_second"] = samplesPerSecond(r);
    j["sampler_peak_bytes"] = r.result.stats.peakBytes;
    if (!r.deviceSeconds.empty()) j["device_seconds"] = r.deviceSeconds;
    if (!r.kernelSeconds.empty()) j["kernel_seconds"] = r.kernelSeconds;
    if (!r.invocations.empty()) {
        const auto [median, p10] = medianAndP10(r.invocations);
        j["dispatches"] = r.invocations.size();
        j["invocations_per_dispatch_median"] = median;
        j["invocations_per_dispatch_p10"] = p10;
        j["trace_listed_darts"] = r.trace.listedDarts;
        j["trace_indirect_dispatches"] = r.trace.dispatches;
    }
    return j;
}

nlohmann::json sizeJson(const SizeRun& run) {
    nlohmann::json j;
    j["width"] = run.size.width;
    j["height"] = run.size.height;
    j["spp"] = run.settings.spp;
    j["identical"] = run.identical;
    j["image"] = run.imageNote;
    j["cpu"] = sideJson(run.cpu);
    j["vulkan"] = sideJson(run.vulkan);
    nlohmann::json ratio;
    auto r = [](double v, double c) { return c > 0.0 ? nlohmann::json(v / c) : nlohmann::json(nullptr); };
    ratio["total"] = r(run.vulkan.totalSeconds, run.cpu.totalSeconds);
    for (const char* st : kStages)
        ratio[st] = r(stageSeconds(run.vulkan.result.stats, st), stageSeconds(run.cpu.result.stats, st));
    j["vulkan_over_cpu"] = ratio;
    return j;
}

// --samplers: one size, both samplers on the CPU with the scene's own tracer.
struct SamplerRun {
    double kdSeconds = 0.0, randomSeconds = 0.0;
    RenderResult kd;
    double samples = 0.0;
};

SamplerRun runSamplers(const BenchOptions& o, const Scene& scene, const RenderSpace& space, const SamplerSettings& s) {
    std::unique_ptr<Integrand> f = makeSceneIntegrand(scene, space, TracerKind::Embree, s.width, s.height, s.seed);
    if (o.warmup) {
        (void)renderKdTree(*f, warmupSettings(s));
        (void)renderRandom(*f, warmupSettings(s));
    }
    SamplerRun r;
    auto t0 = std::chrono::steady_clock::now();
    (void)renderRandom(*f, s);
    r.randomSeconds = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    r.kd = renderKdTree(*f, s);
    r.kdSeconds = secondsSince(t0);
    r.samples = r.kd.stats.get("samples");
    return r;
}

int runSamplerBench(const BenchOptions& o, const std::vector<Size>& sizes, const std::string& scenePath,
                    const Scene& scene, const RenderSpace& space, int threads) {
    const std::string kd = givenKdOptions(o);
    fmt::print("kdar bench --samplers: {}, D = {}, {} CPU threads, Embree tracer{}\n", scenePath, space.D(), threads,
               kd.empty() ? "" : ", kd-tree " + kd);
    fmt::print("{:<10} {:>5} {:>9} {:>9} {:>8} {:>13} {:>13} {:>11} {:>11}\n", "size", "spp", "random s", "kdtree s",
               "kd/rnd", "random us/smp", "sampler us/s", "B/sample", "generations");
    nlohmann::json rows = nlohmann::json::array();
    for (const Size& size : sizes) {
        const SamplerSettings s = settingsFor(o, scene, size);
        const SamplerRun r = runSamplers(o, scene, space, s);
        // Microseconds of wall time per sample: the random sampler's is the integrand's
        // cost (trace + shade + film); the kd-tree's excess over it is the sampler's own.
        const double us = 1e6 / std::max(r.samples, 1.0);
        const double randomUs = r.randomSeconds * us, samplerUs = (r.kdSeconds - r.randomSeconds) * us;
        const double bps = r.kd.stats.get("sampler_bytes_per_sample");
        fmt::print("{:<10} {:>5} {:>9.3f} {:>9.3f} {:>7.2f}x {:>13.3f} {:>13.3f} {:>11.1f} {:>11.0f}\n",
                   fmt::format("{}x{}", size.width, size.height), s.spp, r.randomSeconds, r.kdSeconds,
                   r.kdSeconds / std::max(r.randomSeconds, 1e-9), randomUs, samplerUs, bps,
                   r.kd.stats.get("generations"));
        std::string stages;
        for (const auto& [n, t] : r.kd.stats.stageSeconds) stages += fmt::format("{}{} {:.3f}", stages.empty() ? "" : ", ", n, t);
        fmt::print("{:<10} kd-tree stages: {}\n", "", stages);
        nlohmann::json j;
        j["width"] = size.width;
        j["height"] = size.height;
        j["spp"] = s.spp;
        j["samples"] = r.samples;
        j["random_seconds"] = r.randomSeconds;
        j["kdtree_seconds"] = r.kdSeconds;
        j["random_us_per_sample"] = randomUs;
        j["sampler_us_per_sample"] = samplerUs;
        j["sampler_bytes_per_sample"] = bps;
        j["kdtree_stages"] = nlohmann::json::object();
        for (const auto& [n, t] : r.kd.stats.stageSeconds) j["kdtree_stages"][n] = t;
        rows.push_back(j);
        std::fflush(stdout);
    }
    if (!o.json.empty()) {
        nlohmann::json j;
        j["scene"] = scenePath;
        j["threads"] = threads;
        j["sizes"] = rows;
        writeTextFile(o.json, j.dump(2) + "\n");
    }
    return 0;
}

int runBench(BenchOptions& o) {
    const int modes = int(o.devices) + int(o.samplers) + int(o.grid) + int(o.ranks);
    if (modes != 1)
        throw Error(fmt::format("bench: {}: --devices (the CPU reference against a Vulkan device), --samplers (the "
                                "kd-tree sampler against the random sampler on the CPU), --grid (scenes x samplers "
                                "x spp x parameters against a reference, as CSV) or --ranks (one render over 1, 2, ... "
                                "MPI ranks)",
                                modes > 1 ? "choose one mode" : "say what to benchmark"));
    if ((o.ranks || o.grid) && !givenKdOptions(o).empty())
        throw Error(fmt::format("bench: {} takes the kd-tree's parameters from {}, not {}", o.grid ? "--grid" : "--ranks",
                                o.grid ? "--param NAME=V1,V2 (omega rho u0 ...)" : "the render defaults",
                                givenKdOptions(o)));
    if (o.ranks)
        return runRanks(o.ranksOptions, o.scene.empty() ? defaultScenePath() : o.scene, o.sizes, o.spp, o.seed, o.json);
    if (o.grid) {
        o.gridOptions.threads = o.threads;
        return runGrid(o.gridOptions);
    }
    const std::vector<Size> sizes = parseSizes(o.sizes);
    const std::string scenePath = o.scene.empty() ? defaultScenePath() : o.scene;
    if (!o.json.empty()) checkOutputWritable(o.json);  // fail before minutes of rendering

    Scene scene = loadScene(scenePath, LoadOptions{false});
    for (const std::string& a : scene.approximations) fmt::print(stderr, "kdar: warning: approximated: {}\n", a);
    const RenderSpace space = deriveRenderSpace(scene);
    const int threads = o.threads > 0 ? o.threads : int(std::thread::hardware_concurrency());
    if (o.samplers) return runSamplerBench(o, sizes, scenePath, scene, space, threads);

    nlohmann::json sizesJson = nlohmann::json::array();
    std::string vulkanName;
    bool allIdentical = true;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        SizeRun run;
        run.size = sizes[i];
        run.settings = settingsFor(o, scene, run.size);
        // The device first: a missing one fails before any CPU rendering.
        std::unique_ptr<VulkanRenderDevice> device = openDevice(o, scene, space, run.settings);
        if (i == 0) {
            vulkanName = device->context().info().name;
            const std::string kd = givenKdOptions(o);
            fmt::print("kdar bench --devices: {}, kd-tree sampler, {} spp, seed {}, D = {}, {} CPU threads{}\n",
                       scenePath, run.settings.spp, run.settings.seed, space.D(), threads, kd.empty() ? "" : ", " + kd);
            fmt::print("cpu: C++ reference, shared tracer; {}: {}\n",
                       device->context().info().isLavapipe() ? "lavapipe" : "gpu", vulkanName);
            fmt::print("{}\n\n{}\n", o.warmup ? "untimed 1-spp warm-up per size and device (pipeline JIT not counted)"
                                               : "no warm-up: the first render includes pipeline JIT",
                       tableHeader());
        }
        run.cpu = runCpu(o, scene, space, run.settings);
        run.vulkan = runVulkan(o, *device, run.settings);
        device.reset();
        compareImages(run);
        allIdentical = allIdentical && run.identical;
        printSize(run);
        sizesJson.push_back(sizeJson(run));
    }

    if (!o.json.empty()) {
        nlohmann::json j;
        j["scene"] = scenePath;
        j["sampler"] = "kdtree";
        j["seed"] = o.seed;
        j["kd_options"] = givenKdOptions(o);
        j["threads"] = threads;
        j["warmup"] = o.warmup;
        j["cpu_device"] = "cpu (C++ reference, shared tracer)";
        j["vulkan_device"] = vulkanName;
        j["sizes"] = sizesJson;
        j["identical"] = allIdentical;
        j["peak_rss_bytes"] = peakResidentBytes();
        writeTextFile(o.json, j.dump(2) + "\n");
    }
    if (!allIdentical) {
        fmt::print("kdar bench: the Vulkan and CPU images differ: the Vulkan path should equal "
                   "`--device cpu --tracer shared` bit for bit (run `kdar crosscheck` to find the stage)\n");
        return 1;
    }
    return 0;
}

}  // namespace

Runner addBenchCommand(CLI::App& app) {
    auto o = std::make_shared<BenchOptions>();
    CLI::App* cmd = app.add_subcommand("bench", "Benchmark the kd-tree sampler: --devices (CPU vs Vulkan) or --samplers (vs random)");
    cmd->add_flag("--devices", o->devices, "time the CPU reference and a Vulkan device side by side");
    cmd->add_flag("--samplers", o->samplers, "time the kd-tree sampler against the random sampler on the CPU");
    cmd->add_flag("--grid", o->grid, "scenes x samplers x spp x kd-tree parameters against a reference: one CSV row each");
    addGridOptions(*cmd, o->gridOptions);
    cmd->add_flag("--ranks", o->ranks, "strong scaling: the same render under mpirun over --rank-list ranks");
    addRanksOptions(*cmd, o->ranksOptions);
    cmd->add_option("scene", o->scene, "pbrt-v4 scene file (default: scenes/default.pbrt)");
    cmd->add_option("--sizes", o->sizes, "comma-separated image sizes WIDTHxHEIGHT")->capture_default_str();
    cmd->add_option("--spp", o->spp, "samples per pixel (default: the scene's)")->check(cli::atLeastOne());
    cmd->add_option("--seed", o->seed, "random seed, 0..4294967295")->check(cli::seed32());
    cmd->add_option("--threads", o->threads, "CPU worker threads (0 = all cores)")->check(CLI::Range(0, 4096));
    cmd->add_option("--vulkan-device", o->vulkanDevice, "lavapipe|gpu|auto")
        ->check(CLI::IsMember({"lavapipe", "gpu", "auto"}))
        ->capture_default_str();
    cmd->add_option("--json", o->json, "also write the figures as JSON");
    cmd->add_flag("--warmup,!--no-warmup", o->warmup, "untimed 1-spp render before each timed one (default on)");
    cmd->add_flag("--kernel-times", o->kernelTimes,
                  "--devices: GPU time of each kd kernel (a timestamp pair around each kernel's dispatches)");
    o->kdOptions = addKdTreeOptions(*cmd, o->kd);  // --devices, --samplers: as `kdar render` takes them
    return [o] { return runBench(*o); };
}

}  // namespace kdar::cli
