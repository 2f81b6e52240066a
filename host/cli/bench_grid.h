// bench_grid.h — `kdar bench --grid`: scenes × samplers × spp × kd-tree
// parameters in one process on one device, each configuration over several
// seeds, measured against a cached Sobol reference; one CSV row per
// configuration (docs/benchmarks.md, "The grid"). Figures for people and
// plots (bench/plot_grid.py); nothing here is a pass/fail timing.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace kdar::cli {

struct GridOptions {
    bool quick = false;                // a small grid that finishes in about a minute (CI runs it)
    std::vector<std::string> scenes;   // paths, or names of scenes/*.pbrt
    std::vector<std::string> samplers;
    std::vector<int> spps;
    std::vector<std::string> params;   // "omega=0,0.5,1": kd-tree parameters, the grid is their product
    std::string resolution = "160x120";
    int seeds = 4;
    int referenceSpp = 4096;
    std::string device = "cpu";
    int threads = 0;
    std::string csv;                   // "" = stdout
    std::string referenceCache;        // "" = kdar reference's default cache
};

// Registers the grid's options on the bench subcommand (all but --grid itself).
void addGridOptions(CLI::App& cmd, GridOptions& o);
int runGrid(GridOptions o);

}  // namespace kdar::cli
