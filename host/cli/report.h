// report.h — what a finished command tells the user: the one-line summary of
// time per stage and peak memory, and the same figures as JSON (--stats).
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "kdar/bytes.h"
#include "kdar/render_job.h"

namespace kdar::cli {

std::size_t peakResidentBytes();  // the process's peak RSS (getrusage)

std::string summaryLine(const RenderJob& job, const RenderOutcome& outcome, double totalSeconds);
nlohmann::json statsJson(const RenderJob& job, const RenderOutcome& outcome, double totalSeconds,
                         const std::string& outputPath);

}  // namespace kdar::cli
