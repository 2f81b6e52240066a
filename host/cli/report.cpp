// report.cpp — see report.h.
#include "cli/report.h"

#include <sys/resource.h>

#include <fmt/format.h>

namespace kdar::cli {

std::size_t peakResidentBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return std::size_t(usage.ru_maxrss) * 1024;  // Linux reports KiB
}

namespace {

std::string dimList(const RenderSpace& space) {
    std::string s;
    for (Dim d : space.dims) s += (s.empty() ? "" : " ") + std::string(dimName(d));
    return s;
}

}  // namespace

std::string summaryLine(const RenderJob& job, const RenderOutcome& o, double totalSeconds) {
    const SamplerSettings& s = job.settings;
    (void)s;
    const Image& img = o.result.image;
    std::string stages;
    for (const auto& [name, sec] : o.result.stats.stageSeconds)
        stages += fmt::format("{}{} {:.3f}", stages.empty() ? "" : ", ", name, sec);
    double nt = o.result.stats.get("NT");
    const double nonFinite = o.result.stats.get("nonfinite");
    const double budget = o.result.stats.get("time_budget_seconds", 0.0);
    const std::string budgetNote =
        budget > 0.0 ? fmt::format(", time budget {:g} s (pilot {:g} spp: {:.3f} s)", budget,
                                   o.result.stats.get("pilot_spp"), o.result.stats.get("pilot_seconds"))
                     : "";
    return fmt::format("kdar: {}x{} {} spp, D={} ({}), {} on {}: {:.3f} s [{}]{}, {:.2f} Msamples/s, peak {}{}",
                       img.width, img.height, img.pixelCount() ? nt / double(img.pixelCount()) : 0.0,
                       o.space.D(), dimList(o.space), samplerName(job.sampler), o.deviceUsed,
                       totalSeconds, stages, budgetNote, totalSeconds > 0 ? nt / totalSeconds * 1e-6 : 0.0,
                       formatBytes(double(peakResidentBytes())),
                       nonFinite > 0 ? fmt::format(", WARNING {} non-finite samples removed", nonFinite) : "");
}

nlohmann::json statsJson(const RenderJob& job, const RenderOutcome& o, double totalSeconds,
                         const std::string& outputPath) {
    nlohmann::json j;
    j["scene"] = job.scenePath;
    j["output"] = outputPath;
    j["sampler"] = samplerName(job.sampler);
    j["maxdepth"] = o.maxDepth;
    j["device"] = o.deviceUsed;
    j["width"] = o.result.image.width;
    j["height"] = o.result.image.height;
    j["spp"] = o.settings.spp;
    j["D"] = o.space.D();
    std::vector<std::string> dims;
    for (Dim d : o.space.dims) dims.push_back(dimName(d));
    j["dims"] = dims;
    j["seed"] = job.settings.seed;
    j["seconds_total"] = totalSeconds;
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, sec] : o.result.stats.stageSeconds) stages[name] = sec;
    j["seconds"] = stages;
    nlohmann::json figures = nlohmann::json::object();
    for (const auto& [name, value] : o.result.stats.figures) figures[name] = value;
    j["figures"] = figures;
    j["sampler_peak_bytes"] = o.result.stats.peakBytes;
    j["peak_rss_bytes"] = peakResidentBytes();
    if (o.result.stats.accuracy.enabled) {
        nlohmann::json rows = nlohmann::json::array();
        for (const AccuracyRow& r : o.result.stats.accuracy.rows)
            rows.push_back({{"stage", r.stage}, {"quantity", r.quantity}, {"count", r.count},
                            {"max_rel", r.maxRel}, {"where", r.whereRel}, {"near_zero", r.nearZero},
                            {"max_abs", r.maxAbs}, {"where_abs", r.whereAbs}, {"bound", r.bound},
                            {"worst_error_over_bound", r.worstRatio}, {"where_worst", r.whereRatio},
                            {"over_bound", r.overBound}, {"not_compared", r.skipped}});
        j["accuracy_shadow"] = rows;
    }
    j["approximations"] = o.approximations;
    j["warnings"] = o.warnings;
    return j;
}

}  // namespace kdar::cli
