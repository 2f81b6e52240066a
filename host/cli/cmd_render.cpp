// cmd_render.cpp — `kdar render [SCENE] -o OUT.exr ...`: render a scene to an
// EXR (and optionally a PNG preview and a stats file). Paths are checked
// before sampling, and the outputs are committed together (OutputSet), so a
// failure never leaves a partial file or touches a file the user already had.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/job_options.h"
#include "cli/progress.h"
#include "cli/report.h"
#include "film/exr_io.h"
#include "film/output_file.h"
#include "film/png_preview.h"
#include "kdar/error.h"
#include "kdar/render_job.h"
#include "cpu_reference/parallel.h"
#include "scaleout/mpi_session.h"

namespace kdar::cli {

namespace {

struct RenderOptions {
    JobOptions job;
    std::string output;
    std::string tracer = "embree";
    std::string png;
    bool pngRequested = false;
    std::string statsPath;
    bool half = false;
    bool accuracyShadow = false;
};

// The image format the output's name asks for (pbrt-v4 writes what the Film's
// filename says): .png an 8-bit sRGB PNG (the preview's tone map: clamped, as
// pbrt's PNG), anything but another image format an OpenEXR file; an image
// format kdar does not write is an error naming the path.
bool isPngPath(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    static const char* const unwritten[] = {".pfm", ".hdr", ".tga", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp", ".ppm", ".qoi"};
    for (const char* u : unwritten)
        if (ext == u)
            throw Error(fmt::format("{}: kdar writes OpenEXR (.exr) or PNG (.png) images, not {} (give -o NAME.exr)", path,
                                    ext));
    return ext == ".png";
}

std::string pngPathFor(const RenderOptions& o) {
    if (!o.png.empty()) return o.png;
    std::filesystem::path p(o.output);
    return p.replace_extension(".png").string();
}

int runRender(RenderOptions& o, CLI::App& cmd) {
    RenderJob job = makeJob(o.job, cmd);
    job.settings.accuracyShadow = o.accuracyShadow;
    // Under mpirun every rank runs this; rank 0 checks and writes the outputs,
    // prints, and shows progress (docs/scale-out.md). Ranks on one machine share
    // its cores unless --threads says otherwise.
    scaleout::MpiSession* mpi = scaleout::MpiSession::current();
    const bool distributed = mpi && mpi->distributed();
    const bool root = !distributed || mpi->rank() == 0;
    if (distributed) {
        job.exchange = &mpi->exchange();
        if (!cmd.count("--threads")) job.settings.threads = std::max(1, hardwareThreads() / mpi->localSize());
    }
    job.tracer = o.tracer == "shared" ? TracerChoice::Shared : TracerChoice::Embree;
    // On a Vulkan device the trace kernel traces every ray: a tracer named for
    // such a render would be ignored, so it is refused rather than accepted.
    if (cmd.count("--tracer") &&
        (job.device == DeviceChoice::Gpu || job.device == DeviceChoice::Lavapipe || !job.devices.empty()))
        throw Error(fmt::format("--tracer {} applies to --device cpu (and auto without a GPU); on --device {} the "
                                "trace kernel traces every ray",
                                o.tracer, deviceName(job.device)));
    o.pngRequested = cmd.count("--png") > 0;
    // An empty path given on purpose is a mistake (an unset shell variable), not a
    // request for the default: say so instead of writing somewhere else.
    if (cmd.count("--output") && o.output.empty()) throw Error("-o '': the output path is empty");
    if (cmd.count("--stats") && o.statsPath.empty()) throw Error("--stats '': the stats path is empty");

    ProgressBar progress;
    if (root) job.settings.progress = [&progress](double f) { progress.update(f); };
    job.onSceneLoaded = [&](const std::string& filmFilename) {
        if (!root) return;
        if (o.output.empty()) o.output = filmFilename.empty() ? "kdar.exr" : filmFilename;
        if (isPngPath(o.output) && o.half) throw Error(fmt::format("--half: {} is a PNG (8-bit), not an EXR", o.output));
        // No output may replace the scene or another output (a `--png scene.pbrt`
        // typed for `--png scene.pbrt` would otherwise overwrite the scene).
        std::vector<std::pair<std::string, std::string>> outputs{{"-o", o.output}};
        if (o.pngRequested) {
            if (!o.png.empty() && std::filesystem::path(o.png).extension() != ".png")
                throw Error(fmt::format("--png {}: a PNG path must end in .png (the scene goes before the options "
                                        "or after --png=PATH)",
                                        o.png));
            outputs.emplace_back("--png", pngPathFor(o));
        }
        if (!o.statsPath.empty()) outputs.emplace_back("--stats", o.statsPath);
        std::error_code ec;
        for (size_t i = 0; i < outputs.size(); ++i) {
            const std::filesystem::path a = std::filesystem::weakly_canonical(outputs[i].second, ec);
            if (std::filesystem::weakly_canonical(job.scenePath, ec) == a)
                throw Error(fmt::format("{} {}: that is the scene file", outputs[i].first, outputs[i].second));
            for (size_t j = 0; j < i; ++j)
                if (std::filesystem::weakly_canonical(outputs[j].second, ec) == a)
                    throw Error(fmt::format("{} and {} name the same file {}", outputs[j].first, outputs[i].first,
                                            outputs[i].second));
        }
        for (const auto& [flag, path] : outputs) checkOutputWritable(path);
    };

    auto t0 = std::chrono::steady_clock::now();
    RenderOutcome outcome = renderScene(job);
    if (!root) return 0;  // its share went to rank 0
    for (const std::string& a : outcome.approximations) fmt::print(stderr, "kdar: warning: approximated: {}\n", a);
    if (!outcome.notice.empty()) fmt::print(stderr, "kdar: {}\n", outcome.notice);
    if (!outcome.integratorNote.empty()) fmt::print(stderr, "kdar: note: {}\n", outcome.integratorNote);

    auto tw = std::chrono::steady_clock::now();
    const SamplerSettings& st = outcome.settings;
    std::map<std::string, std::string> metadata{{"kdar:sampler", samplerName(job.sampler)},
                                                {"kdar:spp", std::to_string(st.spp)},
                                                {"kdar:resolution", fmt::format("{}x{}", st.width, st.height)},
                                                {"kdar:kdtree",
                                                 fmt::format("adaptivity {} steer {} generations {} tries {} darts {} "
                                                             "u0 {} u2 {} omega {} knn {} reconstruct {}",
                                                             st.adaptivity,
                                                             outcome.result.stats.get("steered") > 0.0 ? "on" : "off",
                                                             outcome.result.stats.get("generations"), st.dartTries,
                                                             outcome.result.stats.get("darts_per_round"),
                                                             st.u0, st.u2, st.omega, st.knn,
                                                             st.reconstruction == Reconstruction::Cells ? "cells"
                                                                                                         : "density")},
                                                {"kdar:scene", job.scenePath},
                                                {"kdar:seed", std::to_string(job.settings.seed)},
                                                {"kdar:device", outcome.deviceUsed}};
    // All outputs or none: a PNG or stats file that fails leaves the EXR as it was.
    OutputSet outputs;
    if (isPngPath(o.output)) {
        writePngPreview(outputs.add(o.output), outcome.result.image);
        fmt::print(stderr, "kdar: note: {} is an 8-bit sRGB PNG (clamped to 1, as pbrt-v4 writes one); -o NAME.exr "
                           "keeps the HDR image and its AOVs\n",
                   o.output);
    } else {
        writeExr(outputs.add(o.output), outcome.result.image, o.half ? ExrPixelType::Half : ExrPixelType::Float,
                 metadata);
    }
    if (o.pngRequested) writePngPreview(outputs.add(pngPathFor(o)), outcome.result.image);
    outcome.result.stats.addStage("write", std::chrono::duration<double>(std::chrono::steady_clock::now() - tw).count());
    double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o.statsPath.empty()) {
        const std::string json = statsJson(job, outcome, total, o.output).dump(2) + "\n";
        outputs.add(o.statsPath).writeAll(json.data(), json.size());
    }
    outputs.commit();

    fmt::print(stderr, "{}\n", summaryLine(job, outcome, total));
    const AccuracyReport& acc = outcome.result.stats.accuracy;
    if (acc.enabled) {
        fmt::print(stderr, "kdar: accuracy shadow: the float path against double, per stage (docs/limits.md):\n{}",
                   formatAccuracyTable(acc));
        if (acc.overBound() > 0)
            fmt::print(stderr, "kdar: warning: accuracy shadow: {} items over their float-error bound (see 'over')\n",
                       acc.overBound());
    }
    for (const std::string& w : outcome.warnings) fmt::print(stderr, "kdar: warning: {}\n", w);
    fmt::print("{}\n", o.output);
    return 0;
}

}  // namespace

Runner addRenderCommand(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Render a scene to an OpenEXR image");
    addJobOptions(*cmd, o->job, true);
    cmd->add_option("-o,--output", o->output, "output EXR (default: the scene's Film filename)");
    cmd->add_option("--tracer", o->tracer, "CPU tracer: embree (fast) or shared (the shader's BVH code)")
        ->check(CLI::IsMember({"embree", "shared"}));
    cmd->add_option("--png", o->png, "also write a tone-mapped PNG preview (default: OUT with .png)")
        ->expected(0, 1);
    cmd->add_option("--stats", o->statsPath, "write time per stage, memory and sampler figures as JSON");
    cmd->add_flag("--half", o->half, "store RGB as half floats (AOVs stay float)");
    cmd->add_flag("--accuracy-shadow", o->accuracyShadow,
                  "kd-tree on the CPU: recompute every stage in double and print the float path's error per stage "
                  "(also in --stats)");
    return [o, cmd] { return runRender(*o, *cmd); };
}

}  // namespace kdar::cli
