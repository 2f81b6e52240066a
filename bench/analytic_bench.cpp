// analytic_bench.cpp — every sampler against the exact truth of the analytic
// cases (kdar/analytic.h), over several seeds: relMSE, bias² and its share,
// energy error, z-scores of the image and edge-band means, leaks and lost values.
//
//   kdar_analytic_bench [--res WxH] [--spp 4,16,64] [--seeds N] [--cases a,b] [--samplers kdtree,random,sobol,stratified]
//                       [--knn K] [--tries T] [--rho R] [--darts K] [--generations G] [--adaptivity A]
//                       [--u0 N] [--u2 N] [--omega W] [--reconstruct density|cells] [--no-border-extension]
//
// A measurement, never a timed test (docs/benchmarks.md).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "kdar/convergence.h"
#include "kdar/error.h"

using namespace kdar;

namespace {
std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}
}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Every sampler against the exact truth of the analytic cases (kdar/analytic.h)"};
    std::string res = "64x64", spp = "4,16,64", cases, samplerList = "kdtree,random", reconstruct = "density";
    int seeds = 6;
    bool noExtension = false;
    SamplerSettings base;
    app.add_option("--res", res, "image size WIDTHxHEIGHT")->capture_default_str();
    app.add_option("--spp", spp, "comma-separated spp")->capture_default_str();
    app.add_option("--seeds", seeds, "seeds per case, sampler and spp (>= 2: bias and variance apart)")
        ->check(CLI::Range(2, 100000))
        ->capture_default_str();
    app.add_option("--seed", base.seed, "first seed");
    app.add_option("--cases", cases, "comma-separated cases (default: all)");
    app.add_option("--samplers", samplerList, "comma-separated: kdtree, random, sobol, stratified, mitchell, mdas")->capture_default_str();
    app.add_option("--knn", base.knn, "kd-tree noise removal group size (0 = off)");
    app.add_option("--darts", base.darts, "kd-tree darts per round");
    app.add_option("--u0", base.u0, "kd-tree stage-1 leaf size");
    app.add_option("--u2", base.u2, "kd-tree stage-2 leaf size");
    app.add_option("--tries", base.dartTries, "kd-tree Poisson tries per dart");
    app.add_option("--generations", base.generations, "kd-tree generations");
    app.add_option("--adaptivity", base.adaptivity, "kd-tree adaptivity");
    app.add_flag("--no-steer{false}", base.steer, "kd-tree: no steered second generation");
    app.add_option("--rho", base.rho, "kd-tree Poisson radius factor");
    app.add_option("--omega", base.omega, "kd-tree omega of Eq. 1");
    app.add_option("--reconstruct", reconstruct, "density | cells")->check(CLI::IsMember({"density", "cells"}));
    app.add_flag("--no-border-extension", noExtension, "subspaces do not borrow their neighbours' samples");
    CLI11_PARSE(app, argc, argv);
    try {
        int W = 0, H = 0;
        char x = 0;
        if (std::sscanf(res.c_str(), "%d%c%d", &W, &x, &H) != 3 || (x != 'x' && x != 'X') || W <= 0 || H <= 0)
            throw Error("--res " + res + ": expected WIDTHxHEIGHT, e.g. 64x64");
        std::vector<int> spps;
        for (const std::string& v : split(spp)) {
            spps.push_back(std::atoi(v.c_str()));
            if (spps.back() < 1) throw Error("--spp " + spp + ": every entry must be at least 1");
        }
        const std::vector<std::string> caseList = cases.empty() ? analytic::caseNames() : split(cases);
        const std::vector<std::string> samplers = split(samplerList);
        for (const std::string& s : samplers) (void)samplerByName(s);  // an unknown name is an error before any work
        base.reconstruction = reconstruct == "cells" ? Reconstruction::Cells : Reconstruction::Density;
        base.borderExtension = !noExtension;
        std::vector<analytic::AnalyticIntegrand> integrands;
        for (const std::string& name : caseList) integrands.push_back(analytic::makeCase(name, W, H));  // names first

        std::printf("%s\n", analytic::formatRow(nullptr).c_str());
        for (const analytic::AnalyticIntegrand& c : integrands)
            for (int n : spps)
                for (const std::string& s : samplers) {
                    const analytic::SamplerFn fn(samplerByName(s));
                    const analytic::Convergence r = analytic::measure(c, s, fn, base, n, seeds);
                    std::printf("%s\n", analytic::formatRow(&r).c_str());
                    std::fflush(stdout);
                }
    } catch (const Error& e) {
        std::fprintf(stderr, "kdar_analytic_bench: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
