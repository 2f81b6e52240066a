// bench_ranks.h — `kdar bench --ranks`: strong scaling of one render over MPI
// ranks on this machine (docs/scale-out.md). For each image size and rank
// count it runs `mpirun -n R kdar render ...` (this binary), reads rank 0's
// --stats file and reports the render time, stage 1, the gather, the load
// imbalance (max/mean of the ranks' stage-2 time) and the bytes sent, and
// checks that every rank count wrote the bytes of the first. Figures for a
// person to read; the exit code says only that it ran and the images matched.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace kdar::cli {

struct RanksOptions {
    std::vector<int> ranks{1, 2};
    std::string mpirun = "mpirun";
    std::string device = "cpu";
    int repeats = 1;  // the fastest of this many runs per point
};

void addRanksOptions(CLI::App& cmd, RanksOptions& o);
int runRanks(const RanksOptions& o, const std::string& scenePath, const std::string& sizes, int spp,
             unsigned seed, const std::string& json);

}  // namespace kdar::cli
