// mpi_render_test.cpp — `mpirun -n N kdar render` end to end (label mpi;
// docs/scale-out.md): 1–4 ranks write the EXR of one process byte for byte,
// for every bundled scene on the CPU reference (on lavapipe: two scenes, 1 and
// 3 ranks); a rank that
// dies or whose device fails ends the render with a message naming it and
// what had completed, and no output; bad input is reported once; what cannot
// be distributed is refused. Ranks oversubscribe the machine's cores.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "run_cli.h"
#include "temp_dir.h"

using kdar::test::readBytes;
using kdar::test::TempDir;

namespace {

// Containers that restrict ptrace break Open MPI's single-copy shared-memory
// transfers (CMA); copying through the shared segment works everywhere.
// --bind-to none: Open MPI binds each of 1 or 2 ranks to a core, and lavapipe
// keys its shader cache by the CPUs a process may use, so a bound rank found
// none of the kernels the other tests compiled and compiled them again
// (40 s a render; docs/scale-out.md). Oversubscribed ranks gain nothing by
// binding anyway.
const std::string kMpirun = std::string(KDAR_MPIEXEC) +
                            " --oversubscribe --bind-to none --allow-run-as-root --mca btl_vader_single_copy_mechanism none";

struct MpiRun {
    int exitCode;
    std::string output;
};

MpiRun shell(const std::string& cmd) {
    FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
    std::string out;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    const int status = pclose(pipe);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

MpiRun mpirun(int ranks, const std::string& args, const std::string& env = "") {
    return shell(kMpirun + " -n " + std::to_string(ranks) + (env.empty() ? "" : " env " + env) + " " + KDAR_CLI + " " +
                 args);
}

std::string scene(const std::string& name) { return std::string(KDAR_SOURCE_DIR) + "/scenes/" + name; }

size_t count(const std::string& text, const std::string& part) {
    size_t n = 0;
    for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
    return n;
}

}  // namespace

struct SceneOnDevice {
    const char* scene;
    const char* device;
};

void PrintTo(const SceneOnDevice& p, std::ostream* os) { *os << p.scene << " on " << p.device; }

class MpiEveryScene : public ::testing::TestWithParam<SceneOnDevice> {};

TEST_P(MpiEveryScene, OneToFourRanksWriteTheBytesOfOneProcess) {
    TempDir dir("kdar-mpi");
    const std::string device = GetParam().device;
    const std::string common = scene(GetParam().scene) + " --device " + device + " --res 40x30 --spp 4 -o ";
    const kdar::test::CliRun one = kdar::test::runKdar("render " + common + dir.file("one.exr"));
    if (device == "lavapipe" && one.exitCode != 0 && one.output.find("--device lavapipe") != std::string::npos)
        GTEST_SKIP() << "no lavapipe: " << one.output;
    ASSERT_EQ(one.exitCode, 0) << one.output;
    const std::string expected = readBytes(dir.file("one.exr"));
    ASSERT_GT(expected.size(), 1000u);
    // On lavapipe 1 and 3 ranks (one, and an uneven split of the subspaces):
    // each lavapipe process costs ~7 s of kernel compilation and setup, and 2 and
    // 4 ranks split as the CPU runs below show.
    const std::vector<int> ranks = device == "lavapipe" ? std::vector<int>{1, 3} : std::vector<int>{1, 2, 3, 4};
    for (int n : ranks) {
        const std::string out = dir.file("n" + std::to_string(n) + ".exr");
        const MpiRun r = mpirun(n, "render " + common + out + " --stats " + out + ".json");
        ASSERT_EQ(r.exitCode, 0) << n << " ranks:\n" << r.output;
        EXPECT_TRUE(readBytes(out) == expected) << GetParam().scene << ": " << n << " ranks changed the EXR";
        if (n > 1) {
            EXPECT_NE(readBytes(out + ".json").find("\"workers\": " + std::to_string(n)), std::string::npos);
            // One summary line and one output path: only rank 0 speaks.
            EXPECT_EQ(count(r.output, "Msamples/s"), 1u) << r.output;
        }
    }
}

// Every bundled scene on the CPU reference; on lavapipe the two ends of the
// render space, D = 7 (default) and D = 2 (pinhole_static). lavapipe's image of
// every scene equals the CPU reference's (VulkanCrosscheckCli), so the other
// five would check the ranks' split again (5 lavapipe processes each).
std::vector<SceneOnDevice> scenesOnDevices() {
    std::vector<SceneOnDevice> out;
    for (const char* s : {"default.pbrt", "motion_balls.pbrt", "pinhole_static.pbrt", "pool_dof.pbrt",
                          "soft_shadows.pbrt", "street.pbrt", "detailed_dof.pbrt"})
        out.push_back({s, "cpu"});
    for (const char* s : {"default.pbrt", "pinhole_static.pbrt"}) out.push_back({s, "lavapipe"});
    return out;
}

INSTANTIATE_TEST_SUITE_P(Scenes, MpiEveryScene, ::testing::ValuesIn(scenesOnDevices()),
                         [](const auto& info) {
                             const std::string n = info.param.scene;
                             return n.substr(0, n.find('.')) + "_" + info.param.device;
                         });

TEST(MpiRender, ADeadRankEndsTheRenderWithoutOutput) {
    TempDir dir("kdar-mpi");
    const std::string out = dir.file("out.exr");
    std::ofstream(out) << "the user's file\n";
    const MpiRun r = mpirun(2, "render " + scene("default.pbrt") + " --device cpu --res 64x48 --spp 8 -o " + out,
                         "KDAR_FAULT_INJECT=kill:1");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("no output was written"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("Not complete: rank 1 ("), std::string::npos) << r.output;
    EXPECT_EQ(readBytes(out), "the user's file\n");
    EXPECT_EQ(dir.entries().size(), 1u) << "a temporary file was left behind";
}

TEST(MpiRender, AFailingDeviceIsNamedWithItsRankAndSubspaces) {
    TempDir dir("kdar-mpi");
    // ω = 1 (Eq. 1: 5 % of the samples in stage 1) gives tens of subspaces: every
    // rank has several (at the default ω = 0 this image has 3, one per rank).
    const MpiRun r = mpirun(3, "render " + scene("default.pbrt") + " --device cpu --res 128x96 --spp 8 --omega 1 -o " +
                                dir.file("out.exr"),
                         "KDAR_FAULT_INJECT=error:2");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("kdar: error: rank 2 of 3 (device cpu, "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(" subspaces: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("device lost (injected"), std::string::npos) << r.output;
    // Rank 0's account ("Not complete: ... rank 2") follows when mpirun's SIGTERM
    // reaches it before its SIGKILL; mpirun does not always leave that time.
    EXPECT_TRUE(dir.entries().empty());
}

TEST(MpiRender, BadInputIsReportedOnce) {
    TempDir dir("kdar-mpi");
    const MpiRun r = mpirun(3, "render " + dir.file("missing.pbrt") + " -o " + dir.file("out.exr"));
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_EQ(count(r.output, "kdar: error:"), 1u) << r.output;
    EXPECT_NE(r.output.find("missing.pbrt"), std::string::npos) << r.output;
    EXPECT_TRUE(dir.entries().empty());
}

TEST(MpiRender, RefusesWhatItCannotDistribute) {
    TempDir dir("kdar-mpi");
    const std::string base = "render " + scene("default.pbrt") + " --res 16x16 -o " + dir.file("out.exr");
    const struct {
        std::string args, says;
    } cases[] = {
        {base + " --sampler random --spp 2", "only the kd-tree sampler"},
        {base + " --time-budget 2", "--time-budget under mpirun"},
        {"info " + scene("default.pbrt"), "only `kdar render` is distributed"},
        {base + " --spp 2 --accuracy-shadow --device cpu", "run it without mpirun"},
    };
    for (const auto& c : cases) {
        const MpiRun r = mpirun(2, c.args);
        EXPECT_EQ(r.exitCode, 1) << c.args << "\n" << r.output;
        EXPECT_EQ(count(r.output, c.says), 1u) << c.args << "\n" << r.output;
    }
    EXPECT_TRUE(dir.entries().empty());
}

TEST(MpiRender, RanksWithDifferentPlansAreRefused) {
    TempDir dir("kdar-mpi");
    const std::string args = "render " + scene("default.pbrt") + " --device cpu --res 32x24 --spp 4 -o " +
                             dir.file("out.exr");
    const MpiRun r = shell(kMpirun + " -n 1 " + KDAR_CLI + " " + args + " --seed 1 : -n 1 " + KDAR_CLI + " " + args +
                        " --seed 2");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_EQ(count(r.output, "the ranks computed different plans"), 1u) << r.output;
    EXPECT_TRUE(dir.entries().empty());
}
