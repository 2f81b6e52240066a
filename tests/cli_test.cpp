// cli_test.cpp — the kdar binary end to end: render, compare, info, --stats,
// and every bad-input case of the foundation issue, each of which must exit
// non-zero with a clear message and leave an existing output file untouched.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_cli.h"
#include "temp_dir.h"

namespace fs = std::filesystem;

namespace {

using kdar::test::CliRun;
CliRun cli(const std::string& args) { return kdar::test::runKdar(args); }

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

class Cli : public ::testing::Test {
protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("kdar_cli_" + std::to_string(::getpid()) + "_" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
        // A small scene with every effect: moving sphere, lens, area light.
        write("tiny.pbrt", R"(LookAt 0 1 -5  0 0.5 0  0 1 0
Camera "perspective" "float fov" [40] "float lensradius" [0.05] "float focaldistance" [5]
Film "rgb" "integer xresolution" [16] "integer yresolution" [12] "string filename" ["tiny.exr"]
Sampler "independent" "integer pixelsamples" [4]
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4]
  Translate 0 3 0
  Shape "sphere" "float radius" [0.5]
AttributeEnd
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] "integer indices" [0 1 2 0 2 3]
AttributeBegin
  ActiveTransform StartTime
  Translate 0 0.5 0
  ActiveTransform EndTime
  Translate 0.5 0.5 0
  ActiveTransform All
  Shape "sphere" "float radius" [0.5]
AttributeEnd
)");
    }
    void TearDown() override { fs::remove_all(dir); }
    fs::path write(const std::string& name, const std::string& text) {
        std::ofstream(dir / name) << text;
        return dir / name;
    }
    std::string p(const std::string& name) const { return (dir / name).string(); }
    // Runs a failing command and checks that `existing` is untouched.
    void expectFailureKeepsOutput(const std::string& args, const std::string& mustMention) {
        fs::path out = dir / "keep.exr";
        std::ofstream(out) << "precious";
        CliRun r = cli(args + " -o " + out.string());
        EXPECT_NE(r.exitCode, 0) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(mustMention), std::string::npos) << args << "\n" << r.output;
        EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
        EXPECT_EQ(readFile(out), "precious") << args;
        for (const auto& e : fs::directory_iterator(dir))
            EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
    fs::path dir;
};

}  // namespace

TEST_F(Cli, VersionAndHelp) {
    CliRun v = cli("--version");
    EXPECT_EQ(v.exitCode, 0);
    EXPECT_NE(v.output.find("kdar "), std::string::npos);
    for (const char* sub : {"render", "info", "compare"}) {
        CliRun h = cli(std::string(sub) + " --help");
        EXPECT_EQ(h.exitCode, 0) << sub;
        EXPECT_NE(h.output.find("Usage"), std::string::npos) << h.output;
    }
}

TEST_F(Cli, RenderCompareAndStats) {
    std::string a = p("a.exr"), b = p("b.exr"), c = p("c.exr");
    CliRun r1 = cli("render " + p("tiny.pbrt") + " --sampler random --threads 1 -o " + a + " --png --stats " +
                  p("a.json"));
    ASSERT_EQ(r1.exitCode, 0) << r1.output;
    EXPECT_TRUE(fs::exists(a));
    EXPECT_TRUE(fs::exists(p("a.png")));
    CliRun r2 = cli("render " + p("tiny.pbrt") + " --sampler random --threads 2 -o " + b);
    ASSERT_EQ(r2.exitCode, 0) << r2.output;
    CliRun same = cli("compare " + a + " " + b + " --require-identical");
    EXPECT_EQ(same.exitCode, 0) << same.output;
    EXPECT_NE(same.output.find("identical: yes"), std::string::npos) << same.output;

    CliRun r3 = cli("render " + p("tiny.pbrt") + " --sampler random --seed 9 -o " + c);
    ASSERT_EQ(r3.exitCode, 0) << r3.output;
    CliRun differ = cli("compare " + a + " " + c + " --require-identical");
    EXPECT_EQ(differ.exitCode, 1) << differ.output;
    EXPECT_NE(differ.output.find("PSNR"), std::string::npos) << differ.output;

    nlohmann::json j = nlohmann::json::parse(readFile(p("a.json")));
    EXPECT_EQ(j["D"], 7);
    EXPECT_EQ(j["width"], 16);
    EXPECT_EQ(j["figures"]["NT"], 16 * 12 * 4);
    EXPECT_TRUE(j["seconds"].contains("load"));
    EXPECT_GT(j["peak_rss_bytes"].get<double>(), 0.0);
}

// The output's name decides its format, as pbrt-v4's Film filename does: .png
// an 8-bit PNG (and no EXR), another image format kdar does not write an error
// naming it before anything renders, with no file left.
TEST_F(Cli, APngOutputNameWritesAPngAndAnUnwrittenFormatIsRefused) {
    CliRun png = cli("render " + p("tiny.pbrt") + " --sampler random -o " + p("shot.png"));
    ASSERT_EQ(png.exitCode, 0) << png.output;
    const std::string bytes = readFile(p("shot.png"));
    ASSERT_GE(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << "a PNG signature";
    EXPECT_NE(png.output.find("8-bit sRGB PNG"), std::string::npos) << png.output;
    CliRun pfm = cli("render " + p("tiny.pbrt") + " --sampler random -o " + p("shot.pfm"));
    EXPECT_NE(pfm.exitCode, 0);
    EXPECT_NE(pfm.output.find("not .pfm"), std::string::npos) << pfm.output;
    EXPECT_FALSE(fs::exists(p("shot.pfm")));
    CliRun half = cli("render " + p("tiny.pbrt") + " --sampler random --half -o " + p("half.png"));
    EXPECT_NE(half.exitCode, 0);
    EXPECT_FALSE(fs::exists(p("half.png")));
}

TEST_F(Cli, InfoPrintsRenderSpaceWithReasons) {
    CliRun r = cli("info " + p("tiny.pbrt") + " --no-devices");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("D: 7"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("moves during the shutter"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("resolution: 16x12"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("triangles: 2"), std::string::npos) << r.output;
}

// Count and threshold options name what they want: CLI11's PositiveNumber
// said "not in range 0.000000 to 1797693134862315708..." (DBL_MAX written out).
TEST_F(Cli, CountAndThresholdOptionsSayWhatTheyWant) {
    const std::string scene = p("tiny.pbrt");
    const struct {
        std::string args, says;
    } cases[] = {
        {"bench --samplers " + scene + " --sizes 16x12 --spp 0", "must be at least 1, not 0"},
        {"bench --samplers " + scene + " --sizes 16x12 --spp 16,64", "'16,64' is not a whole number"},
        {"bench --grid --scenes " + scene + " --spp-list 4,x", "'x' is not a whole number"},
        {"bench --grid --scenes " + scene + " --ref-spp 0", "must be at least 1, not 0"},
        {"render " + scene + " --outlier-tau -1 -o " + p("tau.exr"), "must be above 0, not -1"},
        {"render " + scene + " --seed -1 -o " + p("seed.exr"), "must be a whole number in 0..4294967295, not -1"},
        {"render " + scene + " --seed 4294967296 -o " + p("seed.exr"), "in 0..4294967295, not 4294967296"},
        {"bench --samplers " + scene + " --sizes 16x12 --seed x", "in 0..4294967295, not x"},
        {"reference " + scene + " --res 8x6 --seed 1e3", "in 0..4294967295, not 1e3"},
    };
    for (const auto& c : cases) {
        CliRun r = cli(c.args);
        EXPECT_NE(r.exitCode, 0) << c.args;
        EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_EQ(r.output.find("179769313486231570"), std::string::npos) << c.args << "\n" << r.output;
    }
}

TEST_F(Cli, BadInputFailsCleanlyAndKeepsExistingOutput) {
    std::string scene = p("tiny.pbrt");
    expectFailureKeepsOutput("render " + p("missing.pbrt"), "missing.pbrt");
    expectFailureKeepsOutput("render " + scene + " --spp 0", "spp");
    expectFailureKeepsOutput("render " + scene + " --res 0x5", "--res");
    expectFailureKeepsOutput("render " + scene + " --res -3x4", "--res");
    expectFailureKeepsOutput("render " + scene + " --res 12", "--res");
    fs::path bad = write("bad.pbrt", "Camera \"perspective\" \"float fov\" [40\nWorldBegin\n");
    expectFailureKeepsOutput("render " + bad.string(), "bad.pbrt:");
    fs::path str = write("str.pbrt", "Film \"rgb\n");
    expectFailureKeepsOutput("render " + str.string(), "str.pbrt:1");
    fs::path unknown = write("unknown.pbrt", "WorldBegin\nFrobnicate 1 2 3\n");
    expectFailureKeepsOutput("render " + unknown.string(), "unknown.pbrt:2");
    fs::path zero = write("zero.pbrt", "Film \"rgb\" \"integer xresolution\" [0]\nWorldBegin\n");
    expectFailureKeepsOutput("render " + zero.string(), "zero.pbrt:1");
}

TEST_F(Cli, UnwritableOutputFailsBeforeRendering) {
    CliRun r = cli("render " + p("tiny.pbrt") + " -o " + p("no/such/dir/out.exr"));
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("no/such/dir"), std::string::npos) << r.output;
    CliRun d = cli("render " + p("tiny.pbrt") + " -o " + dir.string());
    EXPECT_NE(d.exitCode, 0);
    EXPECT_NE(d.output.find("error"), std::string::npos) << d.output;
    EXPECT_TRUE(fs::is_directory(dir));
}

TEST_F(Cli, LavapipeTraceGivesTheCpuSharedTracersImageBitForBit) {
    CliRun lv = cli("render " + p("tiny.pbrt") + " --sampler random --device lavapipe -o " + p("lv.exr"));
    if (lv.output.find("no Vulkan") != std::string::npos || lv.output.find("no lavapipe") != std::string::npos)
        GTEST_SKIP() << "no lavapipe device: " << lv.output;
    ASSERT_EQ(lv.exitCode, 0) << lv.output;
    CliRun cpu = cli("render " + p("tiny.pbrt") + " --sampler random --device cpu --tracer shared -o " + p("cpu.exr"));
    ASSERT_EQ(cpu.exitCode, 0) << cpu.output;
    CliRun same = cli("compare " + p("lv.exr") + " " + p("cpu.exr") + " --require-identical");
    EXPECT_EQ(same.exitCode, 0) << same.output;
}

TEST_F(Cli, CompareRejectsMissingFiles) {
    CliRun r = cli("compare " + p("nope.exr") + " " + p("nope2.exr"));
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("nope.exr"), std::string::npos) << r.output;
}

TEST(CliBench, SamplersReportsTheKdTreesOwnCostNextToRandom) {
    // A benchmark is not a timed test: this checks that it runs and reports.
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt";
    CliRun r = cli("bench --samplers " + scene + " --sizes 16x12,24x16 --spp 4 --no-warmup");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("sampler us/s"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("16x12"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("24x16"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("kd-tree stages: stage1"), std::string::npos) << r.output;
    // Neither mode, or both: a clear error.
    CliRun none = cli("bench " + scene);
    EXPECT_EQ(none.exitCode, 1) << none.output;
    EXPECT_NE(none.output.find("--samplers"), std::string::npos) << none.output;
}

// bench --devices and --samplers take the kd-tree's parameters as render does
// (job_options.h addKdTreeOptions): --no-steer --generations 3 runs three
// generations where the default runs two (the table's last column), and the
// header names what was given. --grid has --param for them and refuses them.
TEST(CliBench, SamplersTakeTheKdTreesParametersAsRenderDoes) {
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt";
    auto generations = [](const std::string& out) {
        std::istringstream in(out.substr(out.find("\n16x12")));
        std::string token, last;
        std::string line;
        std::getline(in, line);  // the empty rest of the header line
        std::getline(in, line);
        std::istringstream row(line);
        while (row >> token) last = token;
        return last;
    };
    CliRun plain = cli("bench --samplers " + scene + " --sizes 16x12 --spp 8 --no-warmup");
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_EQ(generations(plain.output), "2") << plain.output;
    CliRun three = cli("bench --samplers " + scene + " --sizes 16x12 --spp 8 --no-warmup --no-steer --generations 3");
    ASSERT_EQ(three.exitCode, 0) << three.output;
    EXPECT_EQ(generations(three.output), "3") << three.output;
    EXPECT_NE(three.output.find("kd-tree --generations 3 --no-steer"), std::string::npos) << three.output;
    CliRun grid = cli("bench --grid --u0 4");
    EXPECT_EQ(grid.exitCode, 1) << grid.output;
    EXPECT_NE(grid.output.find("--param NAME=V1,V2"), std::string::npos) << grid.output;
}

TEST(CliOutputs, NoOutputMayReplaceTheSceneOrAnotherOutput) {
    kdar::test::TempDir dir("kdar-outputs");
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt";
    const std::string before = readFile(scene);
    // `--png SCENE` (the scene typed after an optional value) must not overwrite the scene.
    CliRun png = cli("render --png " + scene + " --res 8x6 --spp 1 -o " + dir.file("a.exr"));
    EXPECT_EQ(png.exitCode, 1) << png.output;
    EXPECT_NE(png.output.find("must end in .png"), std::string::npos) << png.output;
    CliRun same = cli("render " + scene + " --res 8x6 --spp 1 -o " + dir.file("b.exr") + " --stats " + dir.file("b.exr"));
    EXPECT_EQ(same.exitCode, 1) << same.output;
    EXPECT_NE(same.output.find("name the same file"), std::string::npos) << same.output;
    CliRun self = cli("render " + scene + " --res 8x6 --spp 1 -o " + scene);
    EXPECT_EQ(self.exitCode, 1) << self.output;
    EXPECT_NE(self.output.find("that is the scene file"), std::string::npos) << self.output;
    EXPECT_EQ(readFile(scene), before);
    EXPECT_FALSE(fs::exists(dir.file("a.exr")));
    EXPECT_FALSE(fs::exists(dir.file("b.exr")));
}
