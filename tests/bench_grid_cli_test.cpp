// bench_grid_cli_test.cpp — `kdar bench --grid`: the CSV it promises (one row
// per scene × spp × sampler × kd-tree parameter combination, every figure
// present where it is defined), the estimates that follow from their
// definitions (random's ratios are 1; the break-even cost is what its formula
// gives from the row's own means; bias² needs two seeds), and bad parameters
// refused before anything renders. `--quick` is what CI runs. Never how fast.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.h"
#include "temp_dir.h"

namespace {

using Csv = std::vector<std::map<std::string, std::string>>;

Csv readCsv(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    std::vector<std::string> header;
    Csv rows;
    auto split = [](const std::string& l) {
        std::vector<std::string> out;
        std::stringstream s(l);
        for (std::string f; std::getline(s, f, ',');) out.push_back(f);
        if (!l.empty() && l.back() == ',') out.push_back("");
        return out;
    };
    if (std::getline(in, line)) header = split(line);
    while (std::getline(in, line)) {
        const std::vector<std::string> f = split(line);
        EXPECT_EQ(f.size(), header.size()) << line;
        std::map<std::string, std::string> row;
        for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
        rows.push_back(row);
    }
    return rows;
}

double num(const std::map<std::string, std::string>& r, const std::string& k) { return std::stod(r.at(k)); }

}  // namespace

TEST(BenchGridCli, QuickGridWritesOneRowPerConfigurationWithItsFigures) {
    kdar::test::TempDir dir("kdar-grid");
    const std::string csv = dir.file("grid.csv");
    const auto run = kdar::test::runKdar("bench --grid --quick --ref-cache " + dir.file("refs") + " --csv " + csv);
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const Csv rows = readCsv(kdar::test::readBytes(csv));
    // 2 scenes × 2 spp × (5 baselines + the kd-tree at omega 0 and 1).
    ASSERT_EQ(rows.size(), 2u * 2u * 7u);
    std::map<std::string, const std::map<std::string, std::string>*> randomOf;
    for (const auto& r : rows)
        if (r.at("sampler") == "random") randomOf[r.at("scene") + r.at("spp")] = &r;
    for (const auto& r : rows) {
        const std::string what = r.at("scene") + " " + r.at("sampler") + " " + r.at("params") + " " + r.at("spp");
        EXPECT_EQ(num(r, "samples"), 48.0 * 36.0 * num(r, "spp")) << what;
        EXPECT_EQ(r.at("seeds"), "2") << what;
        EXPECT_GT(num(r, "wall_s"), 0.0) << what;
        EXPECT_GT(num(r, "relmse"), 0.0) << what;
        EXPECT_GT(num(r, "peak_bytes"), 0.0) << what;
        EXPECT_FALSE(r.at("bias2").empty()) << what << ": two seeds give a bias estimate";
        EXPECT_FALSE(r.at("relmse_sd").empty()) << what;
        const auto& rnd = *randomOf.at(r.at("scene") + r.at("spp"));
        EXPECT_NEAR(num(r, "relmse_vs_random_equal_spp"), num(r, "relmse") / num(rnd, "relmse"), 1e-4 * num(r, "relmse_vs_random_equal_spp")) << what;
        if (r.at("sampler") == "random") {
            EXPECT_EQ(r.at("relmse_vs_random_equal_time"), "1") << what;
        }
        if (r.at("sampler") == "kdtree") {
            EXPECT_TRUE(r.at("params") == "omega=0" || r.at("params") == "omega=1") << what;
            EXPECT_FALSE(r.at("subspaces").empty()) << what;
            // Break-even against random from the rows' own means (formula in cmd_bench_grid.cpp).
            const double ek = num(r, "relmse"), tk = num(r, "wall_s"), eb = num(rnd, "relmse"), tb = num(rnd, "wall_s");
            const std::string be = r.at("breakeven_vs_random_us");
            if (ek >= eb) {
                EXPECT_EQ(be, "never") << what;
            } else {
                const double c = std::max(0.0, (ek * tk - eb * tb) / (num(r, "samples") * (eb - ek))) * 1e6;
                // The CSV's figures carry 6 significant digits; where ek·tk and eb·tb
                // nearly cancel, their rounding (≤ 5e-6 each, 2e-5 with margin) dominates.
                const double rounding = 1e6 * 2e-5 * (ek * tk + eb * tb) / (num(r, "samples") * (eb - ek));
                EXPECT_NEAR(std::stod(be), c, 1e-3 * c + rounding + 1e-6) << what;
            }
        } else {
            EXPECT_EQ(r.at("params"), "-") << what;
            EXPECT_TRUE(r.at("subspaces").empty()) << what;
        }
    }
}

TEST(BenchGridCli, BadParametersAreRefusedBeforeRendering) {
    kdar::test::TempDir dir("kdar-grid");
    const std::string csv = dir.file("grid.csv");
    for (const char* bad : {"--param omega", "--param nosuch=1", "--param u0=two", "--param border=maybe"}) {
        const auto run = kdar::test::runKdar(std::string("bench --grid --quick ") + bad + " --ref-cache " + dir.file("refs") + " --csv " + csv);
        EXPECT_EQ(run.exitCode, 1) << bad << "\n" << run.output;
        EXPECT_NE(run.output.find("--param"), std::string::npos) << bad << "\n" << run.output;
        EXPECT_EQ(run.output.find("relMSE"), std::string::npos) << bad << ": rendered before refusing";
        EXPECT_FALSE(std::filesystem::exists(csv)) << bad;
    }
    const auto two = kdar::test::runKdar("bench --grid --devices --csv " + csv);
    EXPECT_EQ(two.exitCode, 1) << two.output;
    EXPECT_NE(two.output.find("choose one mode"), std::string::npos) << two.output;
}
