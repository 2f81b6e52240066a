// cmd_render.cpp — `kdar render [SCENE] -o OUT.exr ...`: render a scene to an
// EXR (and optionally a PNG preview). Paths are checked before sampling, and
// outputs are written atomically, so a failure never leaves a partial file or
// touches a file the user already had.
#include <chrono>
#include <filesystem>
#include <regex>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/report.h"
#include "film/exr_io.h"
#include "film/output_file.h"
#include "film/png_preview.h"
#include "kdar/error.h"
#include "kdar/render_job.h"

namespace kdar::cli {

namespace {

struct RenderOptions {
    std::string scene;
    std::string output;
    std::string resolution;
    int spp = 0;
    std::string sampler = "kdtree";
    std::string tracer = "embree";
    std::string device = "auto";
    std::string png;
    bool pngRequested = false;
    std::string statsPath;
    bool half = false;
    bool strict = false;
    SamplerSettings settings;
};

std::string pngPathFor(const RenderOptions& o) {
    if (!o.png.empty()) return o.png;
    std::filesystem::path p(o.output);
    return p.replace_extension(".png").string();
}

void parseResolution(const std::string& text, RenderJob& job) {
    std::smatch m;
    static const std::regex re(R"(^\s*(-?\d+)\s*[xX]\s*(-?\d+)\s*$)");
    if (!std::regex_match(text, m, re))
        throw Error(fmt::format("--res '{}': expected WIDTHxHEIGHT, e.g. 640x480", text));
    int w = std::stoi(m[1]), h = std::stoi(m[2]);
    if (w <= 0 || h <= 0) throw Error(fmt::format("--res {}: width and height must be positive", text));
    if (double(w) * double(h) > double(1 << 28))
        throw Error(fmt::format("--res {}: more than 2^28 pixels is not supported", text));
    job.width = w;
    job.height = h;
}

int runRender(RenderOptions& o, CLI::App& cmd) {
    RenderJob job;
    job.scenePath = o.scene.empty() ? defaultScenePath() : o.scene;
    job.strict = o.strict;
    job.sampler = o.sampler == "random" ? SamplerKind::Random : SamplerKind::KdTree;
    job.tracer = o.tracer == "shared" ? TracerChoice::Shared : TracerChoice::Embree;
    job.device = o.device == "gpu"        ? DeviceChoice::Gpu
                 : o.device == "lavapipe" ? DeviceChoice::Lavapipe
                 : o.device == "cpu"      ? DeviceChoice::Cpu
                                          : DeviceChoice::Auto;
    if (!o.resolution.empty()) parseResolution(o.resolution, job);
    if (cmd.count("--spp")) {
        if (o.spp <= 0) throw Error(fmt::format("--spp {}: must be at least 1", o.spp));
        job.spp = o.spp;
    }
    job.settings = o.settings;
    o.pngRequested = cmd.count("--png") > 0;

    ProgressBar progress;
    job.settings.progress = [&progress](double f) { progress.update(f); };
    job.onSceneLoaded = [&](const std::string& filmFilename) {
        if (o.output.empty()) o.output = filmFilename.empty() ? "kdar.exr" : filmFilename;
        checkOutputWritable(o.output);
        if (o.pngRequested) checkOutputWritable(pngPathFor(o));
        if (!o.statsPath.empty()) checkOutputWritable(o.statsPath);
    };

    auto t0 = std::chrono::steady_clock::now();
    RenderOutcome outcome = renderScene(job);
    for (const std::string& a : outcome.approximations) fmt::print(stderr, "kdar: warning: approximated: {}\n", a);
    if (!outcome.notice.empty()) fmt::print(stderr, "kdar: {}\n", outcome.notice);

    auto tw = std::chrono::steady_clock::now();
    std::map<std::string, std::string> metadata{{"kdar:sampler", samplerName(job.sampler)},
                                                {"kdar:scene", job.scenePath},
                                                {"kdar:seed", std::to_string(job.settings.seed)},
                                                {"kdar:device", outcome.deviceUsed}};
    writeExr(o.output, outcome.result.image, o.half ? ExrPixelType::Half : ExrPixelType::Float, metadata);
    if (o.pngRequested) writePngPreview(pngPathFor(o), outcome.result.image);
    outcome.result.stats.addStage("write", std::chrono::duration<double>(std::chrono::steady_clock::now() - tw).count());
    double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    fmt::print(stderr, "{}\n", summaryLine(job, outcome, total));
    if (!o.statsPath.empty())
        writeTextFileAtomically(o.statsPath, statsJson(job, outcome, total, o.output).dump(2) + "\n");
    fmt::print("{}\n", o.output);
    return 0;
}

}  // namespace

Runner addRenderCommand(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Render a scene to an OpenEXR image");
    cmd->add_option("scene", o->scene, "pbrt-v4 scene file (default: scenes/default.pbrt)");
    cmd->add_option("-o,--output", o->output, "output EXR (default: the scene's Film filename)");
    cmd->add_option("--res", o->resolution, "resolution WIDTHxHEIGHT, overrides the scene");
    cmd->add_option("--spp", o->spp, "samples per pixel, overrides the scene");
    cmd->add_option("--seed", o->settings.seed, "random seed");
    cmd->add_option("--threads", o->settings.threads, "CPU worker threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--device", o->device, "auto|gpu|lavapipe|cpu")
        ->check(CLI::IsMember({"auto", "gpu", "lavapipe", "cpu"}));
    cmd->add_option("--sampler", o->sampler, "kdtree|random")->check(CLI::IsMember({"kdtree", "random"}));
    cmd->add_option("--tracer", o->tracer, "CPU tracer: embree (fast) or shared (the shader's BVH code)")
        ->check(CLI::IsMember({"embree", "shared"}));
    cmd->add_option("--png", o->png, "also write a tone-mapped PNG preview (default: OUT with .png)")
        ->expected(0, 1);
    cmd->add_option("--stats", o->statsPath, "write time per stage, memory and sampler figures as JSON");
    cmd->add_flag("--half", o->half, "store RGB as half floats (AOVs stay float)");
    cmd->add_flag("--strict", o->strict, "approximated scene features are errors");
    cmd->add_option("--omega", o->settings.omega, "ω of Eq. 1: more, smaller subspaces")->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--rho", o->settings.rho, "Poisson radius factor ρ")->check(CLI::Range(0.5, 0.75));
    cmd->add_option("--u0", o->settings.u0, "max samples per stage-1 leaf (UΩ)")->check(CLI::Range(2, 1 << 20));
    cmd->add_option("--u2", o->settings.u2, "max samples per stage-2 leaf (UΩ₂)")->check(CLI::Range(1, 64));
    cmd->add_option("--darts", o->settings.darts, "darts per subspace per round (K)")->check(CLI::Range(1, 4096));
    cmd->add_option("--mem", o->settings.memBytes, "memory budget in bytes for sample storage")
        ->check(CLI::Range(std::size_t(1) << 16, std::size_t(1) << 40));
    cmd->add_option("--knn", o->settings.knn, "noise removal group size")->check(CLI::Range(1, 64));
    cmd->add_option("--outlier-tau", o->settings.outlierTau, "noise removal threshold τ")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--image-scale", o->settings.imageScale, "scale s of the image dims (0 = by scene)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--validate", o->settings.validate, "check kd-tree invariants between stages");
    return [o, cmd] { return runRender(*o, *cmd); };
}

}  // namespace kdar::cli
