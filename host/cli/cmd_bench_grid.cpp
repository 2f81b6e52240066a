// cmd_bench_grid.cpp — `kdar bench --grid`, see bench_grid.h.
//
// For every scene: the reference (kdar reference's cache: Sobol, CPU, Embree,
// seed 999999, apart from every measured seed), then for every spp, every
// sampler and (kd-tree only) every combination of the --param values, the
// same render at seeds 1..S. A configuration's row holds means over its
// seeds and three estimates that need several:
//   relmse_sd  the standard deviation of relMSE over the seeds;
//   bias2      relMSE's bias part, (S·relMSE(mean image) − mean relMSE)/(S − 1):
//              for an estimator with bias b and variance v per value,
//              E[relMSE] = b² + v and E[relMSE(mean of S)] = b² + v/S;
//   equal-time ratios against random (and the break-even sample cost against
//              random and sobol) from the means, by the 1/N law of unbiased
//              estimators: error × time is what a fixed time buys.
// Break-even: with an extra cost c per sample (slower shading), the kd-tree's
// error × time E_k(T_k + N c) falls below a baseline's E_b(T_b + N c) for
// c > (E_k T_k − E_b T_b) / (N (E_b − E_k)) when E_k < E_b; "never" when the
// kd-tree's error at equal spp is not lower, 0 when it already wins.
#include "cli/bench_grid.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "cli/checks.h"
#include "cli/commands.h"
#include "cli/job_options.h"
#include "cli/reference_cache.h"
#include "film/compare.h"
#include "film/exr_io.h"
#include "film/output_file.h"
#include "kdar/error.h"
#include "job_settings.h"
#include "kdar/render_job.h"

namespace kdar::cli {

namespace {

// A kd-tree parameter the grid can vary: its --param name and how a value
// text sets it (SamplerSettings checks the range when the render starts).
struct GridParameter {
    const char* name;
    std::function<void(SamplerSettings&, const std::string&)> set;
};

double number(const std::string& text, const std::string& what) {
    try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used == text.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    throw Error(fmt::format("--param {}: '{}' is not a number", what, text));
}

int integer(const std::string& text, const std::string& what) {
    const double v = number(text, what);
    if (v != std::floor(v) || std::abs(v) > 2147483647.0) throw Error(fmt::format("--param {}: '{}' is not an integer", what, text));
    return int(v);
}

bool onOff(const std::string& text, const std::string& what) {
    if (text == "on") return true;
    if (text == "off") return false;
    throw Error(fmt::format("--param {}: '{}' must be on or off", what, text));
}

const std::vector<GridParameter>& gridParameters() {
    static const std::vector<GridParameter> all = {
        {"omega", [](SamplerSettings& s, const std::string& v) { s.omega = number(v, "omega"); }},
        {"rho", [](SamplerSettings& s, const std::string& v) { s.rho = float(number(v, "rho")); }},
        {"u0", [](SamplerSettings& s, const std::string& v) { s.u0 = integer(v, "u0"); }},
        {"u2", [](SamplerSettings& s, const std::string& v) { s.u2 = integer(v, "u2"); }},
        {"darts", [](SamplerSettings& s, const std::string& v) { s.darts = integer(v, "darts"); }},
        {"tries", [](SamplerSettings& s, const std::string& v) { s.dartTries = integer(v, "tries"); }},
        {"generations", [](SamplerSettings& s, const std::string& v) { s.generations = integer(v, "generations"); }},
        {"adaptivity", [](SamplerSettings& s, const std::string& v) { s.adaptivity = float(number(v, "adaptivity")); }},
        {"knn", [](SamplerSettings& s, const std::string& v) { s.knn = integer(v, "knn"); }},
        {"border", [](SamplerSettings& s, const std::string& v) { s.borderExtension = onOff(v, "border"); }},
        {"steer", [](SamplerSettings& s, const std::string& v) { s.steer = onOff(v, "steer"); }},
        {"reconstruct",
         [](SamplerSettings& s, const std::string& v) {
             if (v != "density" && v != "cells") throw Error("--param reconstruct: '" + v + "' must be density or cells");
             s.reconstruction = v == "cells" ? Reconstruction::Cells : Reconstruction::Density;
         }},
    };
    return all;
}

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

// One axis of the parameter grid: a parameter and its values.
struct Axis {
    const GridParameter* parameter;
    std::vector<std::string> values;
};

std::vector<Axis> parseAxes(const std::vector<std::string>& specs) {
    std::vector<Axis> axes;
    for (const std::string& spec : specs) {
        const std::size_t eq = spec.find('=');
        const std::string name = spec.substr(0, eq);
        const GridParameter* p = nullptr;
        for (const GridParameter& g : gridParameters())
            if (name == g.name) p = &g;
        if (eq == std::string::npos || !p) {
            std::string names;
            for (const GridParameter& g : gridParameters()) names += std::string(names.empty() ? "" : ", ") + g.name;
            throw Error(fmt::format("--param '{}': expected NAME=V1,V2,... with NAME one of {}", spec, names));
        }
        Axis a{p, splitList(spec.substr(eq + 1))};
        if (a.values.empty()) throw Error(fmt::format("--param '{}': no values", spec));
        SamplerSettings probe;
        for (const std::string& v : a.values) p->set(probe, v);  // a bad value fails before any rendering
        axes.push_back(a);
    }
    return axes;
}

// Every combination of the axes' values, as (name=value ...) lists; one empty
// combination when there are no axes.
std::vector<std::vector<std::pair<const GridParameter*, std::string>>> combinations(const std::vector<Axis>& axes) {
    std::vector<std::vector<std::pair<const GridParameter*, std::string>>> out(1);
    for (const Axis& a : axes) {
        std::vector<std::vector<std::pair<const GridParameter*, std::string>>> next;
        for (const auto& c : out)
            for (const std::string& v : a.values) {
                auto d = c;
                d.emplace_back(a.parameter, v);
                next.push_back(d);
            }
        out = next;
    }
    return out;
}

std::string sceneFile(const std::string& s) {
    if (s.find('/') != std::string::npos || (s.size() > 5 && s.substr(s.size() - 5) == ".pbrt")) return s;
    return (std::filesystem::path(KDAR_SOURCE_DIR) / "scenes" / (s + ".pbrt")).string();
}

// The means of one configuration over its seeds.
struct Row {
    std::string scene, sampler, params;
    int spp = 0, seeds = 0;
    double samples = 0, wall = 0, mse = 0, relmse = 0, relmseSd = 0, psnr = 0, bias2 = NAN;
    double peak = 0, subspaces = NAN, rejected = NAN;
    std::map<std::string, double> stages;
};

const char* const kStageColumns[] = {"stage1", "stage2", "reconstruct", "splat", "sample+trace+film", "initial", "adaptive"};

std::string csvHeader() {
    std::string h = "scene,res,device,sampler,params,spp,seeds,samples,wall_s";
    for (const char* s : kStageColumns) h += fmt::format(",{}_s", s);
    h += ",peak_bytes,bytes_per_sample,subspaces,rejected,mse,relmse,relmse_sd,psnr,bias2,"
         "relmse_vs_random_equal_spp,relmse_vs_random_equal_time,breakeven_vs_random_us,breakeven_vs_sobol_us";
    return h;
}

std::string figure(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : ""; }

// Per-sample cost (µs) above which `k` beats `b` at equal time (see the top).
std::string breakEven(const Row& k, const Row* b) {
    if (!b || &k == b) return "";
    if (!(k.relmse < b->relmse)) return "never";
    const double c = (k.relmse * k.wall - b->relmse * b->wall) / (k.samples * (b->relmse - k.relmse));
    return figure(std::max(0.0, c) * 1e6);
}

Row runConfiguration(const GridOptions& o, const std::string& scene, SamplerKind sampler, int spp,
                     const std::vector<std::pair<const GridParameter*, std::string>>& params, const Image& reference) {
    Row row;
    row.scene = std::filesystem::path(scene).stem().string();
    row.sampler = samplerName(sampler);
    row.spp = spp;
    row.seeds = o.seeds;
    for (const auto& [p, v] : params) row.params += fmt::format("{}{}={}", row.params.empty() ? "" : " ", p->name, v);
    if (row.params.empty()) row.params = "-";
    std::vector<double> relmses;
    std::vector<double> sum;  // the seeds' images, summed for the mean image
    for (int seed = 1; seed <= o.seeds; ++seed) {
        RenderJob job;
        job.scenePath = scene;
        job.sampler = sampler;
        job.device = deviceByName(o.device);
        job.tracer = job.device == DeviceChoice::Cpu ? TracerChoice::Embree : TracerChoice::Shared;
        const auto [w, h] = parseResolution(o.resolution, "--res");
        job.width = w;
        job.height = h;
        job.spp = spp;
        job.settings.seed = uint32_t(seed);
        job.settings.threads = o.threads;
        for (const auto& [p, v] : params) p->set(job.settings, v);
        // mdas keeps every sample and refuses a tree above --mem; the grid measures
        // it wherever it fits in half the machine (its peak is in the row).
        if (sampler == SamplerKind::Mdas) job.settings.memBytes = std::size_t(availableMemoryBytes() / 2);
        const auto t0 = std::chrono::steady_clock::now();
        const RenderOutcome out = renderScene(job);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const CompareResult c = compareImages(out.result.image, reference);
        const RenderStats& st = out.result.stats;
        row.wall += wall / o.seeds;
        row.mse += c.mse / o.seeds;
        row.relmse += c.relMse / o.seeds;
        row.psnr += c.psnr / o.seeds;
        row.peak = std::max(row.peak, double(st.peakBytes));
        row.samples = double(out.settings.width) * out.settings.height * out.settings.spp;
        for (const auto& [name, s] : st.stageSeconds) row.stages[name] += s / o.seeds;
        if (sampler == SamplerKind::KdTree) {
            row.subspaces = st.get("NDelta");
            row.rejected = (std::isfinite(row.rejected) ? row.rejected : 0.0) + st.get("rejected") / o.seeds;
        }
        relmses.push_back(c.relMse);
        const std::vector<float>& rgb = out.result.image.rgb;
        if (sum.empty()) sum.assign(rgb.size(), 0.0);
        for (std::size_t i = 0; i < rgb.size(); ++i) sum[i] += rgb[i];
        fmt::print(stderr, "kdar bench --grid: {} {} {} spp {} seed {}: relMSE {:.3e}, {:.2f} s\n", row.scene,
                   row.sampler, spp, row.params, seed, c.relMse, wall);
    }
    double var = 0.0;
    for (double r : relmses) var += (r - row.relmse) * (r - row.relmse);
    row.relmseSd = o.seeds > 1 ? std::sqrt(var / (o.seeds - 1)) : NAN;
    if (o.seeds > 1) {
        Image mean = reference;
        mean.aovs.clear();
        for (std::size_t i = 0; i < sum.size(); ++i) mean.rgb[i] = float(sum[i] / o.seeds);
        Image ref = reference;
        ref.aovs.clear();
        const double meanRel = compareImages(mean, ref).relMse;
        row.bias2 = (o.seeds * meanRel - row.relmse) / (o.seeds - 1);
    }
    return row;
}

void applyQuick(GridOptions& o) {
    if (o.scenes.empty()) o.scenes = {"default", "pinhole_static"};
    if (o.samplers.empty()) o.samplers = samplerNames();
    if (o.spps.empty()) o.spps = {4, 16};
    if (o.params.empty()) o.params = {"omega=0,1"};
    o.resolution = "48x36";
    o.seeds = std::min(o.seeds, 2);
    o.referenceSpp = std::min(o.referenceSpp, 256);
}

}  // namespace

void addGridOptions(CLI::App& cmd, GridOptions& o) {
    cmd.add_flag("--quick", o.quick,
                 "with --grid: 2 scenes at 48x36, every sampler, 4 and 16 spp, omega 0 and 1, 2 seeds, a 256-spp reference");
    cmd.add_option("--scenes", o.scenes, "with --grid: scene files or names in scenes/ (default: every bundled scene)")
        ->delimiter(',');
    cmd.add_option("--sampler-list", o.samplers, "with --grid: samplers (default: all)")->delimiter(',')
        ->check(CLI::IsMember(samplerNames()));
    cmd.add_option("--spp-list", o.spps, "with --grid: samples per pixel (default: 4,16,64)")->delimiter(',')
        ->check(cli::atLeastOne());
    cmd.add_option("--param", o.params,
                   "with --grid: a kd-tree parameter and its values, NAME=V1,V2 (omega rho u0 u2 darts tries generations "
                   "adaptivity knn border steer reconstruct); repeat for a product grid");
    cmd.add_option("--res", o.resolution, "with --grid: WIDTHxHEIGHT")->capture_default_str();
    cmd.add_option("--seeds", o.seeds, "with --grid: seeds per configuration")->check(CLI::Range(1, 1000))->capture_default_str();
    cmd.add_option("--ref-spp", o.referenceSpp, "with --grid: the Sobol reference's spp")->check(cli::atLeastOne())
        ->capture_default_str();
    cmd.add_option("--device", o.device, "with --grid: cpu|lavapipe|gpu|auto")
        ->check(CLI::IsMember({"cpu", "lavapipe", "gpu", "auto"}))
        ->capture_default_str();
    cmd.add_option("--csv", o.csv, "with --grid: write the rows here (default: stdout)");
    cmd.add_option("--ref-cache", o.referenceCache, "with --grid: reference cache directory (default: kdar reference's)");
}

int runGrid(GridOptions o) {
    if (o.quick) applyQuick(o);
    if (o.scenes.empty())
        o.scenes = {"default", "pinhole_static", "motion_balls", "pool_dof", "soft_shadows", "street", "detailed_dof"};
    if (o.samplers.empty()) o.samplers = samplerNames();
    if (o.spps.empty()) o.spps = {4, 16, 64};
    parseResolution(o.resolution, "--res");
    const std::vector<Axis> axes = parseAxes(o.params);
    if (!o.csv.empty()) checkOutputWritable(o.csv);  // fail before minutes of rendering

    std::vector<std::string> lines = {csvHeader()};
    for (const std::string& name : o.scenes) {
        const std::string scene = sceneFile(name);
        ReferenceOptions ro;
        ro.scene = scene;
        ro.resolution = o.resolution;
        ro.spp = o.referenceSpp;
        ro.threads = o.threads;
        ro.cacheDir = o.referenceCache;
        const Image reference = readExr(ensureReference(ro));
        for (int spp : o.spps) {
            std::vector<Row> rows;
            for (const std::string& s : o.samplers) {
                const SamplerKind kind = *samplerKindByName(s);
                if (kind == SamplerKind::KdTree)
                    for (const auto& c : combinations(axes)) rows.push_back(runConfiguration(o, scene, kind, spp, c, reference));
                else
                    rows.push_back(runConfiguration(o, scene, kind, spp, {}, reference));
            }
            const Row* random = nullptr;
            const Row* sobol = nullptr;
            for (const Row& r : rows) {
                if (r.sampler == "random") random = &r;
                if (r.sampler == "sobol") sobol = &r;
            }
            for (const Row& r : rows) {
                std::string line = fmt::format("{},{},{},{},{},{},{},{:.0f},{}", r.scene, o.resolution, o.device, r.sampler,
                                               r.params, r.spp, r.seeds, r.samples, figure(r.wall));
                for (const char* s : kStageColumns) line += "," + figure(r.stages.count(s) ? r.stages.at(s) : NAN);
                line += fmt::format(",{:.0f},{},{},{},{},{},{},{},{}", r.peak, figure(r.peak / r.samples),
                                    figure(r.subspaces), figure(r.rejected), figure(r.mse), figure(r.relmse),
                                    figure(r.relmseSd), figure(r.psnr), figure(r.bias2));
                line += "," + (random ? figure(r.relmse / random->relmse) : std::string());
                line += "," + (random ? figure(r.relmse * r.wall / (random->relmse * random->wall)) : std::string());
                const bool kd = r.sampler == "kdtree";
                line += "," + (kd ? breakEven(r, random) : std::string());
                line += "," + (kd ? breakEven(r, sobol) : std::string());
                lines.push_back(line);
            }
        }
    }
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    if (o.csv.empty()) fmt::print("{}", text);
    else writeTextFile(o.csv, text);
    return 0;
}

}  // namespace kdar::cli
