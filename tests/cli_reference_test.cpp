// cli_reference_test.cpp — `kdar reference`: the Sobol render it claims to be
// (bitwise the same as `kdar render --sampler sobol` with its settings), a
// variance channel, a cache keyed by what decides the pixels, and no output
// for a bad scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "film/exr_io.h"
#include "run_cli.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using kdar::test::CliRun;

namespace {

CliRun cli(const std::string& args) { return kdar::test::runKdar(args); }

const std::string kScene = std::string(KDAR_SOURCE_DIR) + "/scenes/motion_balls.pbrt";

// The last line of stdout+stderr that names an .exr: the path kdar printed.
std::string printedPath(const std::string& output) {
    std::string last, line;
    std::istringstream in(output);
    while (std::getline(in, line))
        if (line.size() > 4 && line.compare(line.size() - 4, 4, ".exr") == 0 && line.find(' ') == std::string::npos)
            last = line;
    return last;
}

}  // namespace

TEST(CliReference, IsTheSobolRenderWithAVarianceChannelAndIsCached) {
    kdar::test::TempDir dir("kdar-reference");
    const std::string cache = dir.file("cache");
    const std::string args = kScene + " --res 24x16 --spp 64 --cache " + cache;
    const CliRun first = cli("reference " + args);
    ASSERT_EQ(first.exitCode, 0) << first.output;
    const std::string path = printedPath(first.output);
    ASSERT_FALSE(path.empty()) << first.output;
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    EXPECT_EQ(fs::path(path).parent_path(), fs::path(cache));

    kdar::ExrMetadata meta;
    const kdar::Image ref = kdar::readExr(path, &meta);
    EXPECT_EQ(meta["kdar:sampler"], "sobol");
    EXPECT_EQ(meta["kdar:spp"], "64");
    ASSERT_TRUE(ref.aovs.count("variance"));
    double v = 0.0;
    for (float x : ref.aovs.at("variance")) v += x;
    EXPECT_GT(v, 0.0) << "motion blur edges vary within a pixel";

    // The same bits as the render it stands for.
    const CliRun render = cli("render " + kScene + " --res 24x16 --spp 64 --sampler sobol --device cpu --seed 999999 -o " +
                              dir.file("sobol.exr"));
    ASSERT_EQ(render.exitCode, 0) << render.output;
    EXPECT_EQ(kdar::readExr(dir.file("sobol.exr")).rgb, ref.rgb);

    // A second call finds it and renders nothing (the file is not rewritten).
    const auto written = fs::last_write_time(path);
    const CliRun again = cli("reference " + args);
    ASSERT_EQ(again.exitCode, 0) << again.output;
    EXPECT_EQ(printedPath(again.output), path);
    EXPECT_NE(again.output.find("cached"), std::string::npos) << again.output;
    EXPECT_EQ(fs::last_write_time(path), written);

    // The same scene named another way is the same key (the bytes decide).
    const CliRun viaDotDot =
        cli("reference " + std::string(KDAR_SOURCE_DIR) + "/scenes/../scenes/motion_balls.pbrt --res 24x16 --spp 64 --cache " + cache);
    ASSERT_EQ(viaDotDot.exitCode, 0) << viaDotDot.output;
    EXPECT_EQ(printedPath(viaDotDot.output), path);
    EXPECT_NE(viaDotDot.output.find("cached"), std::string::npos) << viaDotDot.output;

    // Another spp or an edited scene is another key.
    const CliRun other = cli("reference " + kScene + " --res 24x16 --spp 32 --cache " + cache);
    ASSERT_EQ(other.exitCode, 0) << other.output;
    EXPECT_NE(printedPath(other.output), path);
    const std::string scene = dir.file("ball.pbrt");
    const std::string text =
        "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\nWorldBegin\n"
        "LightSource \"point\" \"rgb I\" [10 10 10] \"point3 from\" [0 2 5]\nShape \"sphere\" \"float radius\" 1\n";
    std::ofstream(scene) << text;
    const CliRun plain = cli("reference " + scene + " --res 8x8 --spp 4 --cache " + cache);
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    std::ofstream(scene) << text << "# edited\n";
    const CliRun edited = cli("reference " + scene + " --res 8x8 --spp 4 --cache " + cache);
    ASSERT_EQ(edited.exitCode, 0) << edited.output;
    EXPECT_NE(printedPath(edited.output), printedPath(plain.output)) << "an edited scene reused the old reference";
    EXPECT_EQ(edited.output.find("cached"), std::string::npos) << edited.output;

    // An edit in an included file is another key too.
    std::ofstream(dir.file("light.pbrt")) << "LightSource \"point\" \"rgb I\" [10 10 10] \"point3 from\" [0 2 5]\n";
    std::ofstream(scene) << "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\nInclude \"light.pbrt\"\n"
                            "Shape \"sphere\"\n";
    const CliRun included = cli("reference " + scene + " --res 8x8 --spp 4 --cache " + cache);
    ASSERT_EQ(included.exitCode, 0) << included.output;
    std::ofstream(dir.file("light.pbrt")) << "LightSource \"point\" \"rgb I\" [20 20 20] \"point3 from\" [0 2 5]\n";
    const CliRun brighter = cli("reference " + scene + " --res 8x8 --spp 4 --cache " + cache);
    ASSERT_EQ(brighter.exitCode, 0) << brighter.output;
    EXPECT_NE(printedPath(brighter.output), printedPath(included.output)) << "an edited Include reused the old reference";
}

TEST(CliReference, ABadSceneLeavesNoOutput) {
    kdar::test::TempDir dir("kdar-reference-bad");
    std::ofstream(dir.file("bad.pbrt")) << "WorldBegin\nShape \"teapot\"\n";
    const CliRun r = cli("reference " + dir.file("bad.pbrt") + " --res 8x8 --spp 4 --cache " + dir.file("cache"));
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("bad.pbrt:2"), std::string::npos) << r.output;
    std::error_code ec;
    EXPECT_TRUE(!fs::exists(dir.file("cache"), ec) || fs::is_empty(dir.file("cache"), ec)) << "a partial reference";
    const CliRun o = cli("reference " + dir.file("bad.pbrt") + " --res 8x8 --spp 4 -o " + dir.file("out.exr"));
    EXPECT_EQ(o.exitCode, 1);
    EXPECT_FALSE(fs::exists(dir.file("out.exr")));
}

// The cache key hashes the shared headers that decide a reference's pixels
// (host/CMakeLists.txt, KDAR_PIXEL_SOURCES, listed by name): every header in
// shaders/tracer/ must be among them, or editing it would reuse stale
// references (as layered.h once did).
TEST(ReferenceCache, KeyCoversEveryTracerHeader) {
    std::ifstream in(KDAR_PIXEL_SOURCES_FILE);
    ASSERT_TRUE(in) << KDAR_PIXEL_SOURCES_FILE;
    std::vector<fs::path> listed;
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) listed.push_back(fs::weakly_canonical(line));
    int headers = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(fs::path(KDAR_SOURCE_DIR) / "shaders" / "tracer")) {
        if (e.path().extension() != ".h") continue;
        ++headers;
        EXPECT_NE(std::find(listed.begin(), listed.end(), fs::weakly_canonical(e.path())), listed.end())
            << e.path() << " is not in the reference cache's key (host/CMakeLists.txt)";
    }
    EXPECT_GE(headers, 13);
}
