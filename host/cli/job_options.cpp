// job_options.cpp — see job_options.h.
#include "cli/job_options.h"

#include <cstdlib>
#include <regex>
#include <tuple>

#include <fmt/format.h>

#include "cli/checks.h"
#include "cli/commands.h"
#include "kdar/error.h"
#include "kdar/limits.h"
#include "kdar/sampler.h"
#include "multi_device.h"

namespace kdar::cli {

std::pair<int, int> parseResolution(const std::string& text, const std::string& what) {
    std::smatch m;
    static const std::regex re(R"(^\s*(-?\d{1,12})\s*[xX]\s*(-?\d{1,12})\s*$)");
    if (!std::regex_match(text, m, re))
        throw Error(fmt::format("{} '{}': expected WIDTHxHEIGHT, e.g. 640x480", what, text));
    // At most 12 digits each: stoll cannot overflow, and the checks below see the true value.
    const long long w = std::stoll(m[1]), h = std::stoll(m[2]);
    if (w <= 0 || h <= 0) throw Error(fmt::format("{} {}: width and height must be positive", what, text));
    if (w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
        throw Error(fmt::format("{} {}: at most {} pixels a side and {} pixels in all (2^28) are supported", what,
                                text, kMaxImageSide, kMaxImagePixels));
    return {int(w), int(h)};
}

std::vector<CLI::Option*> addKdTreeOptions(CLI::App& cmd, SamplerSettings& s) {
    std::vector<CLI::Option*> opts;
    opts.push_back(cmd.add_option("--omega", s.omega, "ω of Eq. 1: more, smaller subspaces")->check(CLI::Range(0.0, 1.0)));
    opts.push_back(cmd.add_option("--rho", s.rho, "Poisson radius factor ρ")->check(CLI::Range(0.5, 0.75)));
    opts.push_back(cmd.add_option("--u0", s.u0, "max samples per stage-1 leaf (UΩ)")->check(CLI::Range(2, 1 << 20)));
    opts.push_back(cmd.add_option("--u2", s.u2, "max samples per stage-2 leaf (UΩ₂)")->check(CLI::Range(1, 16)));
    opts.push_back(cmd.add_option("--darts", s.darts,
                   "darts per subspace per round (K; 0 = chosen by the plan; with one try K does not change the image)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str());
    // Sizes as people write them: 512MiB, 8m (k, m, g = 1000^n; ki, mi, gi = 1024^n).
    opts.push_back(cmd.add_option("--mem", s.memBytes,
                   "memory budget for sample storage, bytes or a size (64KiB .. 1TiB: 512MiB, 2GB, 8m)")
        ->transform(CLI::AsSizeValue(true))
        // (CLI11 runs an option's transforms last-added first: this sees the text before AsSizeValue,
        // which would wrap a negative number round to 2^64 - n)
        ->transform(CLI::Validator(
            [](std::string& v) { return v.find('-') == std::string::npos ? std::string() : "a size must not be negative"; },
            "", "non-negative size"))
        ->check(CLI::Range(std::size_t(1) << 16, std::size_t(1) << 40)));
    opts.push_back(cmd.add_option("--waves", s.waveSubspaces, "at most N subspaces per stage-2 wave (0 = from --mem)")
        ->check(CLI::Range(0, 1 << 30)));
    opts.push_back(cmd.add_option("--knn", s.knn, "noise removal group size: 0 = off (the default), 2..16")
        ->check(CLI::IsMember({0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}))
        ->capture_default_str());
    opts.push_back(cmd.add_option("--tries", s.dartTries,
                   "Poisson tries per dart (1 = the stratum's scrambled Sobol points: no radius, --rho unused)")
        ->check(CLI::Range(1, 4096))
        ->capture_default_str());
    opts.push_back(cmd.add_option("--generations", s.generations,
                   "stage-2 dart generations G (1..8); G > 1: unsteered generations, as with --no-steer")
        ->check(CLI::Range(1, 8))
        ->capture_default_str());
    opts.push_back(cmd.add_option("--adaptivity", s.adaptivity,
                   "share of each generation's darts placed by error, the rest by volume (0..1)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str());
    opts.push_back(cmd.add_flag("--no-steer{false}", s.steer,
                 "stage 2 in one generation planned from stage 1 alone, not two with the second steered by each "
                 "pixel's neighbours (docs/sampler.md, \"Steering\")"));
    opts.push_back(cmd.add_option("--outlier-tau", s.outlierTau, "noise removal threshold τ")->check(cli::aboveZero()));
    opts.push_back(cmd.add_option("--image-scale", s.imageScale, "scale s of the image dims: 0 = by scene, else 1/1024..1024")
        ->check([](const std::string& v) -> std::string {
            const float scale = std::strtof(v.c_str(), nullptr);
            if (scale == 0.0f || (scale >= kMinImageScale && scale <= kMaxImageScale)) return "";
            return v + " must be 0 (chosen by the scene) or in [1/1024, 1024]";
        }));
    opts.push_back(cmd.add_flag("--validate", s.validate, "check kd-tree invariants between stages"));
    return opts;
}

void addJobOptions(CLI::App& cmd, JobOptions& o, bool withSampler) {
    cmd.add_option("scene", o.scene, "pbrt-v4 scene file (default: scenes/default.pbrt)");
    cmd.add_option("--res", o.resolution, "resolution WIDTHxHEIGHT, overrides the scene");
    cmd.add_option("--spp", o.spp, "samples per pixel, overrides the scene");
    cmd.add_option("--seed", o.settings.seed, "random seed, 0..4294967295")->check(cli::seed32());
    cmd.add_option("--threads", o.settings.threads, "CPU worker threads (0 = all cores)")
        ->check(CLI::Range(0, 4096));  // a range the message can print (NonNegativeNumber prints DBL_MAX)
    cmd.add_option("--device", o.device,
                   "auto|gpu|lavapipe|cpu; render also takes several Vulkan devices: all (every GPU) or a list such as "
                   "gpu,gpu or gpu:1,gpu:3 (docs/scale-out.md)");
    if (withSampler)
        cmd.add_option("--sampler", o.sampler,
                       "kdtree (adaptive) | random | sobol (Owen-scrambled) | stratified (jittered, padded) | mitchell "
                       "(image-plane adaptive) | mdas (Hachisuka 2008, sequential): the same "
                       "spp, tracer and film for all")
            ->check(CLI::IsMember(samplerNames()));
    if (withSampler)
        cmd.add_option("--quality", o.quality,
                       "draft (sobol 4 spp) | balanced (sobol 16) | final (sobol 64): presets from the measured "
                       "equal-time results; --sampler, --spp or --time-budget override their part")
            ->check(CLI::IsMember({"draft", "balanced", "final"}));
    if (withSampler)  // render only: crosscheck compares fixed work
        cmd.add_option("--time-budget", o.timeBudget,
                       "seconds the render should take: spp is chosen from a pilot (instead of --spp)")
            ->check(CLI::Range(1e-3, 1e7));
    cmd.add_flag("--strict", o.strict, "approximated scene features and non-finite radiance samples are errors");
    cmd.add_option("--reconstruct", o.reconstruct, "density (default) | cells (the paper's Eq. 10)")
        ->check(CLI::IsMember({"density", "cells"}));
    cmd.add_flag("--no-border-extension", o.noBorderExtension, "subspaces do not borrow their neighbours' samples");
    addKdTreeOptions(cmd, o.settings);
}

RenderJob makeJob(const JobOptions& o, const CLI::App& cmd) {
    RenderJob job;
    job.scenePath = o.scene.empty() ? defaultScenePath() : o.scene;
    job.strict = o.strict;
    // The names are samplerName's (--sampler checked them against samplerNames()).
    if (auto k = samplerKindByName(o.sampler)) job.sampler = *k;
    // One device by name, or several (render only: its renderScene spreads the
    // kd-tree's subspaces over them; other commands refuse a list).
    if (o.device == "all" || o.device.find(',') != std::string::npos || o.device.rfind("gpu:", 0) == 0)
        job.devices = parseDeviceList(o.device);
    else if (o.device == "auto" || o.device == "gpu" || o.device == "lavapipe" || o.device == "cpu")
        job.device = deviceByName(o.device);
    else
        throw Error(fmt::format("--device {}: not a device: auto, gpu, lavapipe, cpu, or for render several: all, "
                                "gpu,gpu, gpu:N,...",
                                o.device));
    if (!o.resolution.empty()) std::tie(job.width, job.height) = parseResolution(o.resolution, "--res");
    if (cmd.count("--spp")) {
        if (o.spp <= 0) throw Error(fmt::format("--spp {}: must be at least 1", o.spp));
        job.spp = o.spp;
    }
    if (cmd.get_option_no_throw("--time-budget") && cmd.count("--time-budget")) job.timeBudgetSeconds = o.timeBudget;
    // --quality: the measured best at equal time (docs/RESULTS.md) is sobol on
    // every bundled scene, so each preset is sobol at a sample count; an explicit
    // --sampler, --spp or --time-budget wins over the preset's choice.
    if (!o.quality.empty()) {
        if (!cmd.count("--sampler")) job.sampler = SamplerKind::Sobol;
        if (!job.spp && !job.timeBudgetSeconds) job.spp = o.quality == "draft" ? 4 : o.quality == "balanced" ? 16 : 64;
    }
    job.settings = o.settings;
    job.settings.reconstruction = o.reconstruct == "cells" ? Reconstruction::Cells : Reconstruction::Density;
    if (o.noBorderExtension) job.settings.borderExtension = false;
    return job;
}

}  // namespace kdar::cli
