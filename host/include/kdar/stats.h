// stats.h — what a render reports: named figures and per-stage times, in the
// order they were recorded, so the CLI summary and `--stats FILE.json` show the
// same thing.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "kdar/accuracy.h"

namespace kdar {

struct RenderStats {
    std::vector<std::pair<std::string, double>> figures;   // e.g. {"NT", 1e6}
    std::vector<std::pair<std::string, double>> stageSeconds;  // e.g. {"stage1", 0.12}
    std::size_t peakBytes = 0;                              // sampler's own peak memory
    AccuracyReport accuracy;  // the accuracy shadow's table (SamplerSettings::accuracyShadow), else empty

    void set(const std::string& name, double value) {
        for (auto& f : figures)
            if (f.first == name) { f.second = value; return; }
        figures.emplace_back(name, value);
    }
    void addStage(const std::string& name, double seconds) {
        for (auto& s : stageSeconds)
            if (s.first == name) { s.second += seconds; return; }
        stageSeconds.emplace_back(name, seconds);
    }
    double get(const std::string& name, double fallback = 0.0) const {
        for (const auto& f : figures)
            if (f.first == name) return f.second;
        return fallback;
    }
};

}  // namespace kdar
