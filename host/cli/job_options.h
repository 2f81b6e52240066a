// job_options.h — the options that say what to render, shared by `kdar render`
// and `kdar crosscheck` (scene, resolution, spp, seed, device, sampler and its
// parameters), and their translation into a RenderJob.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "kdar/render_job.h"

namespace kdar::cli {

struct JobOptions {
    std::string scene;
    std::string resolution;
    int spp = 0;
    double timeBudget = 0.0;
    std::string quality;  // "" = no preset
    std::string sampler = "kdtree";
    std::string device = "auto";
    bool strict = false;
    std::string reconstruct = "density";
    bool noBorderExtension = false;
    SamplerSettings settings;
};

// withSampler: also --sampler kdtree|random (crosscheck checks the kd-tree path only).
void addJobOptions(CLI::App& cmd, JobOptions& o, bool withSampler);
// The kd-tree sampler's parameters (--omega ... --validate) into s; part of
// addJobOptions, and of `kdar bench --devices / --samplers`. Returns the options
// (a caller can tell which were given).
std::vector<CLI::Option*> addKdTreeOptions(CLI::App& cmd, SamplerSettings& s);
// "640x480" → {640, 480}; kdar::Error naming `what` (the option) for a malformed
// text, a non-positive side, or a size beyond kdar/limits.h.
std::pair<int, int> parseResolution(const std::string& text, const std::string& what);

// kdar::Error for a malformed --res or --spp.
RenderJob makeJob(const JobOptions& o, const CLI::App& cmd);

}  // namespace kdar::cli
