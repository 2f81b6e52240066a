// cmd_bench_ranks.cpp — `kdar bench --ranks` (bench_ranks.h).
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/bench_ranks.h"
#include "film/output_file.h"
#include "kdar/error.h"

namespace kdar::cli {

namespace {

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string readAll(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct Point {
    int ranks = 0;
    double wall = 0.0;  // mpirun start to end, launch included
    nlohmann::json stats;
    std::string exr;
};

Point runOnce(const RanksOptions& o, const std::filesystem::path& dir, int ranks, const std::string& renderArgs) {
    const std::filesystem::path exr = dir / fmt::format("r{}.exr", ranks), stats = dir / fmt::format("r{}.json", ranks),
                                log = dir / fmt::format("r{}.log", ranks);
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    const std::string cmd = fmt::format("{} --oversubscribe{} -n {} {} render {} -o {} --stats {} > {} 2>&1", o.mpirun,
                                        ::geteuid() == 0 ? " --allow-run-as-root" : "", ranks, shellQuote(self),
                                        renderArgs, shellQuote(exr.string()), shellQuote(stats.string()),
                                        shellQuote(log.string()));
    const auto t0 = std::chrono::steady_clock::now();
    const int status = std::system(cmd.c_str());
    Point p;
    p.ranks = ranks;
    p.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (status != 0)
        throw Error(fmt::format("bench --ranks: `mpirun -n {} kdar render` failed:\n{}", ranks, readAll(log)));
    p.stats = nlohmann::json::parse(readAll(stats));
    p.exr = readAll(exr);
    return p;
}

double seconds(const nlohmann::json& stats, const char* stage) {
    const auto& s = stats.at("seconds");
    return s.contains(stage) ? s.at(stage).get<double>() : 0.0;
}

double figure(const nlohmann::json& stats, const char* name, double fallback = 0.0) {
    const auto& f = stats.at("figures");
    return f.contains(name) ? f.at(name).get<double>() : fallback;
}

}  // namespace

void addRanksOptions(CLI::App& cmd, RanksOptions& o) {
    cmd.add_option("--rank-list", o.ranks, "--ranks: the rank counts, comma-separated")
        ->delimiter(',')
        ->check(CLI::Range(1, 4096))
        ->capture_default_str();
    cmd.add_option("--mpirun", o.mpirun, "--ranks: the MPI launcher")->capture_default_str();
    cmd.add_option("--rank-device", o.device, "--ranks: the device of every rank (cpu|lavapipe|gpu)")
        ->check(CLI::IsMember({"cpu", "lavapipe", "gpu"}))
        ->capture_default_str();
    cmd.add_option("--repeats", o.repeats, "--ranks: runs per point, the fastest is reported")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
}

int runRanks(const RanksOptions& o, const std::string& scenePath, const std::string& sizes, int spp, unsigned seed,
             const std::string& json) {
    if (std::system((o.mpirun + " --version > /dev/null 2>&1").c_str()) != 0)
        throw Error(fmt::format("bench --ranks: `{} --version` failed: it needs Open MPI's launcher (Debian: "
                                "openmpi-bin) and a kdar built with MPI",
                                o.mpirun));
    if (!json.empty()) checkOutputWritable(json);
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / fmt::format("kdar-bench-ranks-{}", ::getpid());
    std::filesystem::create_directories(dir);
    struct Cleanup {
        std::filesystem::path d;
        ~Cleanup() { std::filesystem::remove_all(d); }
    } cleanup{dir};

    nlohmann::json rows = nlohmann::json::array();
    bool identical = true;
    fmt::print("{:<10} {:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>10} {:>8} {:>6}\n", "size", "ranks",
               "wall", "render", "stage1", "stage2", "wait", "gather", "imbalance", "planned", "sent MB", "speedup",
               "s1+g%");
    std::stringstream list(sizes);
    for (std::string size; std::getline(list, size, ',');) {
        std::string args = fmt::format("{} --device {} --res {} --seed {}", shellQuote(scenePath), o.device, size, seed);
        if (spp > 0) args += fmt::format(" --spp {}", spp);
        double base = 0.0;
        std::string baseExr;
        for (int ranks : o.ranks) {
            Point best;
            for (int k = 0; k < o.repeats; ++k) {
                Point p = runOnce(o, dir, ranks, args);
                if (k == 0 || p.stats.at("seconds_total").get<double>() < best.stats.at("seconds_total").get<double>())
                    best = std::move(p);
            }
            const nlohmann::json& st = best.stats;
            const double render = st.at("seconds_total").get<double>();
            const double s1 = seconds(st, "stage1"), s2 = seconds(st, "stage2"), gather = seconds(st, "gather"),
                         wait = seconds(st, "wait");
            if (baseExr.empty()) base = render, baseExr = best.exr;
            const bool same = best.exr == baseExr;
            identical = identical && same;
            fmt::print("{:<10} {:>5} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>9.3f} {:>9.3f} {:>10.2f} "
                       "{:>7.2f}x {:>5.1f}{}\n",
                       size, ranks, best.wall, render, s1, s2, wait, gather, figure(st, "load_imbalance", 1.0),
                       figure(st, "planned_imbalance", 1.0), figure(st, "bytes_gathered") / 1e6, base / render,
                       100.0 * (s1 + gather) / render, same ? "" : "  IMAGE DIFFERS");
            std::fflush(stdout);
            nlohmann::json row;
            row["size"] = size;
            row["ranks"] = ranks;
            row["wall_seconds"] = best.wall;
            row["render_seconds"] = render;
            row["seconds"] = st.at("seconds");
            row["load_imbalance"] = figure(st, "load_imbalance", 1.0);
            row["planned_imbalance"] = figure(st, "planned_imbalance", 1.0);
            row["bytes_gathered"] = figure(st, "bytes_gathered");
            row["subspaces"] = figure(st, "NDelta");
            row["samples"] = figure(st, "NT");
            row["identical_to_first"] = same;
            for (int w = 0; w < ranks; ++w) {
                const std::string key = fmt::format("worker{}_stage2_seconds", w);
                if (st.at("figures").contains(key)) row["rank_stage2_seconds"].push_back(st.at("figures").at(key));
            }
            rows.push_back(row);
        }
    }
    if (!json.empty()) {
        nlohmann::json j;
        j["scene"] = scenePath;
        j["device"] = o.device;
        j["rows"] = rows;
        j["identical"] = identical;
        writeTextFile(json, j.dump(2) + "\n");
    }
    fmt::print("wall: mpirun launch to exit; render: rank 0's load-to-image time (its --stats seconds_total); "
               "wait: rank 0 idle for the last share; gather: unpacking and folding the shares; imbalance: max/mean "
               "of the ranks' stage-2 seconds; planned: the same of the balancer's cost model; s1+g%: stage 1 and "
               "gather of the render time\n");
    if (!identical) {
        fmt::print("kdar bench: rank counts wrote different images: a distributed render must give the bits of one "
                   "process\n");
        return 1;
    }
    return 0;
}

}  // namespace kdar::cli
