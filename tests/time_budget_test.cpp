// time_budget_test.cpp — --time-budget: the spp chosen from the pilot follows
// the linear cost model the docs state (docs/time-budget.md), within its
// bounds, and a budgeted render is an ordinary render at the chosen spp.
// Whether renders end near their budget is a benchmark's question
// (bench/time_budget.sh), never a timed unit test's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "kdar/render_job.h"
#include "run_cli.h"
#include "temp_dir.h"

using kdar::sppForTimeBudget;

TEST(TimeBudget, SppFollowsTheLinearModelWithinItsBounds) {
    // 10 s budget, 1 s spent, the pilot took 1/8 s for 1 spp: 3/4 of the 9 s
    // left holds 6.75 / 0.125 = 54 spp (binary fractions: exact in double).
    EXPECT_EQ(sppForTimeBudget(10.0, 1.0, 0.125, 1, 0.75), 54);
    // The same cost per spp measured at 2 spp.
    EXPECT_EQ(sppForTimeBudget(10.0, 1.0, 0.25, 2, 0.75), 54);
    EXPECT_EQ(sppForTimeBudget(10.0, 1.0, 0.125, 1, 1.0), 72);
    // The default margin, 0.9: 8.1 / 0.125 = 64.8, rounded down.
    EXPECT_EQ(sppForTimeBudget(10.0, 1.0, 0.125, 1), 64);
    // Spent already, or no room for one spp: one spp, never zero or negative.
    EXPECT_EQ(sppForTimeBudget(1.0, 2.0, 0.1, 1), 1);
    EXPECT_EQ(sppForTimeBudget(1.0, 0.0, 5.0, 1), 1);
    // A pilot too fast to time, or an enormous budget: the spp limit.
    EXPECT_EQ(sppForTimeBudget(1e7, 0.0, 0.0, 1), 2147483647);
    EXPECT_EQ(sppForTimeBudget(1e7, 0.0, 1e-6, 1), 2147483647);
    // The kd-tree's s·log2(s·P) model at P = 76800 pixels: fewer spp than the
    // linear estimate, s·log2(sP) within one spp of S·log2(2P).
    const double P = 76800.0, S = 40.0;
    const int s = sppForTimeBudget(10.0, 1.0, 9.0 * 0.9 / S, 1, 0.9, P);
    EXPECT_LT(s, int(S));
    EXPECT_LE(s * std::log2(s * P), S * std::log2(2.0 * P));
    EXPECT_GT((s + 1) * std::log2((s + 1) * P), S * std::log2(2.0 * P));
}

TEST(TimeBudget, ABudgetedRenderReportsItsPilotAndSppAndRefusesSppWithIt) {
    kdar::test::TempDir dir("kdar-budget");
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt";
    for (const std::string sampler : {"kdtree", "sobol"}) {
        const std::string stats = dir.file(sampler + ".json");
        const kdar::test::CliRun r = kdar::test::runKdar("render " + scene + " --res 32x24 --device cpu --sampler " +
                                                         sampler + " --time-budget 2 --stats " + stats + " -o " +
                                                         dir.file(sampler + ".exr"));
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const std::string json = kdar::test::readBytes(stats);
        EXPECT_NE(json.find("\"time_budget_seconds\": 2"), std::string::npos) << json;
        // 2k (the 3k-spp pilot less the k-spp one) or 3k (timer noise hid the
        // difference), k = 1, 4, 16 or 64; the kd-tree's pilots start at 2 spp
        // (k = 2, 8, 32, 128: at 1 spp it would store its darts).
        const size_t at = json.find("\"pilot_spp\": ");
        ASSERT_NE(at, std::string::npos) << json;
        const int pilot = std::atoi(json.c_str() + at + 13);
        const int first = sampler == "kdtree" ? 2 : 1;
        bool expected = false;
        for (int k = first; k <= 64 * first; k *= 4) expected = expected || pilot == 2 * k || pilot == 3 * k;
        EXPECT_TRUE(expected) << json;
        EXPECT_NE(r.output.find("time budget 2"), std::string::npos) << r.output;
    }
    const kdar::test::CliRun both =
        kdar::test::runKdar("render " + scene + " --spp 4 --time-budget 1 -o " + dir.file("x.exr"));
    EXPECT_EQ(both.exitCode, 1) << both.output;
    EXPECT_NE(both.output.find("give one of them"), std::string::npos) << both.output;
    const kdar::test::CliRun zero = kdar::test::runKdar("render " + scene + " --time-budget 0 -o " + dir.file("y.exr"));
    EXPECT_EQ(zero.exitCode, 1) << zero.output;
}

// --quality presets pick sobol and a sample count; an explicit --sampler or
// --spp overrides its part, --time-budget the count.
TEST(QualityPresets, PickSobolAndASampleCountUnlessTold) {
    kdar::test::TempDir dir("kdar-quality");
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt";
    auto run = [&](const std::string& args) {
        const std::string stats = dir.file("s.json");
        const kdar::test::CliRun r =
            kdar::test::runKdar("render " + scene + " --res 16x12 --device cpu " + args + " --stats " + stats + " -o " +
                                dir.file("q.exr"));
        EXPECT_EQ(r.exitCode, 0) << r.output;
        return kdar::test::readBytes(stats);
    };
    const std::string draft = run("--quality draft");
    EXPECT_NE(draft.find("\"sampler\": \"sobol\""), std::string::npos) << draft;
    EXPECT_NE(draft.find("\"spp\": 4,"), std::string::npos) << draft;
    EXPECT_NE(run("--quality final").find("\"spp\": 64,"), std::string::npos);
    const std::string kd = run("--quality balanced --sampler kdtree");
    EXPECT_NE(kd.find("\"sampler\": \"kdtree\""), std::string::npos) << kd;
    EXPECT_NE(kd.find("\"spp\": 16,"), std::string::npos) << kd;
    EXPECT_NE(run("--quality final --spp 2").find("\"spp\": 2,"), std::string::npos);
    EXPECT_EQ(kdar::test::runKdar("render " + scene + " --quality best -o " + dir.file("x.exr")).exitCode, 1);
}
