// analytic_bench.cpp — every sampler against the exact truth of the analytic
// cases (kdar/analytic.h), over several seeds: relMSE, bias² and its share,
// energy error, z-scores of the image and edge-band means, leaks and lost values.
//
//   kdar_analytic_bench [--res WxH] [--spp 4,16,64] [--seeds N] [--cases a,b] [--samplers kdtree,random]
//                       [--knn K] [--tries T] [--rho R] [--darts K] [--generations G] [--adaptivity A] [--u2 N] [--omega W] [--reconstruct density|cells]
//
// A measurement, never a timed test (docs/benchmarks.md).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "kdar/convergence.h"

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
    int W = 64, H = 64, seeds = 6;
    std::vector<int> spps{4, 16, 64};
    std::vector<std::string> cases = analytic::caseNames(), samplers{"kdtree", "random"};
    SamplerSettings base;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--res") std::sscanf(v.c_str(), "%dx%d", &W, &H);
        else if (a == "--seeds") seeds = std::atoi(v.c_str());
        else if (a == "--cases") cases = split(v);
        else if (a == "--samplers") samplers = split(v);
        else if (a == "--knn") base.knn = std::atoi(v.c_str());
        else if (a == "--darts") base.darts = std::atoi(v.c_str());
        else if (a == "--u2") base.u2 = std::atoi(v.c_str());
        else if (a == "--u0") base.u0 = std::atoi(v.c_str());
        else if (a == "--seed") base.seed = uint32_t(std::atoi(v.c_str()));
        else if (a == "--no-extension") base.borderExtension = v != "1";
        else if (a == "--tries") base.dartTries = std::atoi(v.c_str());
        else if (a == "--generations") base.generations = std::atoi(v.c_str());
        else if (a == "--adaptivity") base.adaptivity = float(std::atof(v.c_str()));
        else if (a == "--rho") base.rho = float(std::atof(v.c_str()));
        else if (a == "--omega") base.omega = std::atof(v.c_str());
        else if (a == "--reconstruct") base.reconstruction = v == "cells" ? Reconstruction::Cells : Reconstruction::Density;
        else if (a == "--spp") {
            spps.clear();
            for (const std::string& x : split(v)) spps.push_back(std::atoi(x.c_str()));
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    std::printf("%s\n", analytic::formatRow(nullptr).c_str());
    for (const std::string& name : cases) {
        const analytic::AnalyticIntegrand c = analytic::makeCase(name, W, H);
        for (int spp : spps)
            for (const std::string& s : samplers) {
                analytic::SamplerFn fn = s == "random" ? analytic::SamplerFn(renderRandom)
                                                       : analytic::SamplerFn([](const Integrand& f, const SamplerSettings& st) {
                                                             return renderKdTree(f, st);
                                                         });
                const analytic::Convergence r = analytic::measure(c, s, fn, base, spp, seeds);
                std::printf("%s\n", analytic::formatRow(&r).c_str());
                std::fflush(stdout);
            }
    }
    return 0;
}
