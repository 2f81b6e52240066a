// vulkan_bench_cli_test.cpp — `kdar bench --devices` end to end at tiny sizes:
// it runs, prints a row per size and device plus the ratio row, finds the two
// images bit-identical, writes parseable JSON with every size, and fails
// clearly on bad arguments or a missing device. It never checks how fast
// anything is: timings belong to the benchmark's output, not to a test.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_cli.h"
#include "temp_dir.h"
#include "vulkan_fixture.h"

using kdar::vk::test::contains;
using kdar::vk::test::testDeviceName;

namespace {

using kdar::test::CliRun;
CliRun kdarCli(const std::string& args) { return kdar::test::runKdar(args); }


std::vector<std::string> tokens(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string t; in >> t;) out.push_back(t);
    return out;
}

// A table row "SIZE DEVICE total stage1 ..." for that size and device label.
bool hasRow(const std::string& output, const std::string& size, const std::string& device) {
    std::istringstream in(output);
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> t = tokens(line);
        if (t.size() >= 3 && t[0] == size && t[1] == device) return true;
    }
    return false;
}

std::size_t count(const std::string& text, const std::string& part) {
    std::size_t n = 0;
    for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++n;
    return n;
}

std::string readFile(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST(VulkanBenchCli, DevicesSideBySideAndBitIdentical) {
    kdar::test::TempDir dir("kdar-bench");
    const std::string json = dir.file("bench.json");
    CliRun r = kdarCli(std::string("bench --devices --sizes 16x12,24x16 --spp 2 --vulkan-device ") +
                       testDeviceName() + " --json " + json);
    ASSERT_EQ(r.exitCode, 0) << r.output;

    nlohmann::json j = nlohmann::json::parse(readFile(json));
    ASSERT_TRUE(j["sizes"].is_array()) << j.dump(2);
    ASSERT_EQ(j["sizes"].size(), 2u) << j.dump(2);
    const std::string vulkanLabel = j["sizes"][0]["vulkan"]["device"].get<std::string>();
    EXPECT_TRUE(vulkanLabel == "lavapipe" || vulkanLabel == "gpu") << vulkanLabel;
    if (std::string(testDeviceName()) != "auto") {
        EXPECT_EQ(vulkanLabel, testDeviceName());
    }

    for (const char* size : {"16x12", "24x16"}) {
        EXPECT_TRUE(hasRow(r.output, size, "cpu")) << size << "\n" << r.output;
        EXPECT_TRUE(hasRow(r.output, size, vulkanLabel)) << size << "\n" << r.output;
        EXPECT_TRUE(hasRow(r.output, size, "vk/cpu")) << size << "\n" << r.output;
    }
    EXPECT_EQ(count(r.output, "bit-identical"), 2u) << r.output;
    EXPECT_TRUE(contains(r.output, "stage1 s")) << r.output;
    EXPECT_TRUE(contains(r.output, "GPU timestamps: rounds")) << r.output;
    EXPECT_TRUE(contains(r.output, "invocations per dispatch: median")) << r.output;

    EXPECT_EQ(j["identical"], true);
    EXPECT_FALSE(j["vulkan_device"].get<std::string>().empty());
    const int widths[] = {16, 24}, heights[] = {12, 16};
    for (std::size_t i = 0; i < 2; ++i) {
        const nlohmann::json& s = j["sizes"][i];
        EXPECT_EQ(s["width"], widths[i]);
        EXPECT_EQ(s["height"], heights[i]);
        EXPECT_EQ(s["spp"], 2);
        EXPECT_EQ(s["identical"], true);
        for (const char* side : {"cpu", "vulkan"}) {
            EXPECT_GT(s[side]["seconds_total"].get<double>(), 0.0) << side;
            for (const char* stage : {"stage1", "stage2", "reconstruct", "splat"})
                EXPECT_TRUE(s[side]["seconds"].contains(stage)) << side << " " << stage;
            EXPECT_GT(s[side]["samples"].get<double>(), 0.0) << side;
        }
        EXPECT_EQ(s["cpu"]["samples"], s["vulkan"]["samples"]);
        // Every round records at least a select, a dart list and an insert
        // dispatch, and the one-try throw and the trace indirectly over the
        // list, which holds the stage-2 darts (stage 1's samples are traced
        // apart); the p10 of invocations per dispatch is at most its median.
        ASSERT_TRUE(s["vulkan"].contains("dispatches")) << s.dump(2);
        const double rounds = s["vulkan"]["rounds"].get<double>();
        EXPECT_GT(rounds, 0.0);
        EXPECT_GE(s["vulkan"]["dispatches"].get<double>(), 3.0 * rounds);
        EXPECT_GE(s["vulkan"]["trace_indirect_dispatches"].get<double>(), rounds);
        EXPECT_GT(s["vulkan"]["trace_listed_darts"].get<double>(), 0.0);
        EXPECT_LT(s["vulkan"]["trace_listed_darts"].get<double>(), s["vulkan"]["samples"].get<double>());
        EXPECT_GE(s["vulkan"]["invocations_per_dispatch_median"].get<double>(),
                  s["vulkan"]["invocations_per_dispatch_p10"].get<double>());
        EXPECT_GE(s["vulkan"]["invocations_per_dispatch_p10"].get<double>(), 1.0);
        EXPECT_TRUE(s["vulkan"]["device_seconds"].contains("rounds"));
        EXPECT_TRUE(s["vulkan_over_cpu"].contains("total"));
    }
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"bench.json"});  // no temp file left behind
}

// --kernel-times: a timestamp pair around each kernel's dispatches. With the
// defaults (one try, direct darts) a round runs kd_select, kd_trace_list,
// kd_throw_one, kd_trace and kd_insert_direct, and the splat its three kernels; never the
// Poisson throw or the splitting insert. The kernels' times are what the stages
// report, and no stage time is lost (its stage pair is not recorded then).
TEST(VulkanBenchCli, KernelTimesNameEveryKernelThatRan) {
    kdar::test::TempDir dir("kdar-bench");
    const std::string json = dir.file("bench.json");
    CliRun r = kdarCli(std::string("bench --devices --sizes 24x16 --spp 2 --kernel-times --vulkan-device ") +
                       testDeviceName() + " --json " + json);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "per kernel: ")) << r.output;
    const nlohmann::json v = nlohmann::json::parse(readFile(json))["sizes"][0]["vulkan"];
    ASSERT_TRUE(v.contains("kernel_seconds")) << v.dump(2);
    const nlohmann::json& k = v["kernel_seconds"];
    double kernelsSum = 0.0;
    for (const char* ran : {"kd_select", "kd_trace_list", "kd_throw_one", "kd_trace", "kd_insert_direct",
                            "kd_splat_samples", "kd_splat_leaves", "kd_splat_pixels"}) {
        ASSERT_TRUE(k.contains(ran)) << ran << "\n" << k.dump(2);
        EXPECT_GT(k[ran].get<double>(), 0.0) << ran;
        EXPECT_TRUE(contains(r.output, std::string(ran) + " ")) << ran << "\n" << r.output;
    }
    for (const char* idle : {"kd_throw", "kd_insert"})
        EXPECT_TRUE(!k.contains(idle) || k[idle].get<double>() == 0.0) << idle << "\n" << k.dump(2);
    for (const auto& [name, sec] : k.items()) kernelsSum += sec.get<double>();
    double stagesSum = 0.0;
    for (const auto& [name, sec] : v["device_seconds"].items()) stagesSum += sec.get<double>();
    EXPECT_NEAR(kernelsSum, stagesSum, 1e-9 + 1e-9 * stagesSum);
    EXPECT_GT(v["device_seconds"]["rounds"].get<double>(), 0.0);
}

TEST(VulkanBenchCli, BadArgumentsFailClearly) {
    CliRun none = kdarCli("bench --sizes 16x12");
    EXPECT_EQ(none.exitCode, 1) << none.output;
    EXPECT_TRUE(contains(none.output, "--devices")) << none.output;
    CliRun bad = kdarCli("bench --devices --sizes 16x12,24by16");
    EXPECT_EQ(bad.exitCode, 1) << bad.output;
    EXPECT_TRUE(contains(bad.output, "'24by16': expected WIDTHxHEIGHT")) << bad.output;
    CliRun zero = kdarCli("bench --devices --sizes 0x12");
    EXPECT_EQ(zero.exitCode, 1) << zero.output;
    EXPECT_TRUE(contains(zero.output, "must be positive")) << zero.output;
    CliRun missing = kdarCli("bench --devices /no/such/scene.pbrt --sizes 16x12");
    EXPECT_EQ(missing.exitCode, 1) << missing.output;
    EXPECT_TRUE(contains(missing.output, "/no/such/scene.pbrt")) << missing.output;
}

TEST(VulkanBenchCli, NoDeviceOfTheKindIsAClearError) {
    // Only meaningful where no GPU is present (lavapipe-only machines, CI).
    if (kdar::vk::test::gpuPresent()) GTEST_SKIP() << "a GPU is present";
    CliRun r = kdarCli("bench --devices --sizes 16x12 --spp 1 --vulkan-device gpu");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_TRUE(contains(r.output, "bench --devices needs a Vulkan device (--vulkan-device gpu)")) << r.output;
}
