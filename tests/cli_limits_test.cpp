// cli_limits_test.cpp — the kdar binary at the edges of what it accepts
// (kdar/limits.h, docs/limits.md): usage errors in one line and exit 1, sizes
// beyond the limits refused before anything is allocated, empty output paths,
// and samples of non-finite radiance (removed and reported; --strict refuses).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "film/exr_io.h"
#include "job_settings.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "run_cli.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using kdar::test::CliRun;

namespace {

CliRun cli(const std::string& args) { return kdar::test::runKdar(args); }

const std::string kScene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt";

// A point light of intensity 3e38 a tenth of a unit from a white sphere: every
// input is a finite float, but I/r² = 3e40 overflows, so lit samples are +Inf.
const char* kOverflowScene = R"(LookAt 0 0 5  0 0 0  0 1 0
Camera "perspective" "float fov" [30]
Film "rgb" "integer xresolution" [12] "integer yresolution" [12] "string filename" ["hot.exr"]
WorldBegin
LightSource "point" "rgb I" [3e38 3e38 3e38] "point3 from" [0 0 1.1]
Material "diffuse" "rgb reflectance" [1 1 1]
Shape "sphere" "float radius" [1]
)";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

// A CLI11 usage error is one kdar line and exit 1 (not the whole help and 105).
TEST(CliLimits, UsageErrorsAreOneLineAndExitOne) {
    const CliRun seed = cli("render " + kScene + " --seed 4294967296 --res 8x6 --spp 1");
    EXPECT_EQ(seed.exitCode, 1) << seed.output;
    EXPECT_TRUE(contains(seed.output, "kdar: error:")) << seed.output;
    EXPECT_TRUE(contains(seed.output, "--seed")) << seed.output;
    EXPECT_TRUE(contains(seed.output, "kdar render --help")) << seed.output;
    EXPECT_FALSE(contains(seed.output, "Options:")) << "the help was printed:\n" << seed.output;
    // A 100 000-character token is not echoed whole.
    const CliRun longToken = cli("render " + kScene + " --bogus " + std::string(100000, 'a'));
    EXPECT_EQ(longToken.exitCode, 1);
    EXPECT_TRUE(contains(longToken.output, "characters ...]")) << longToken.output.substr(0, 300);
    EXPECT_LT(longToken.output.size(), 1000u);
    // A negative thread count names the option and a range a person can read.
    const CliRun threads = cli("render " + kScene + " --threads -1 --res 8x6 --spp 1");
    EXPECT_EQ(threads.exitCode, 1) << threads.output;
    EXPECT_TRUE(contains(threads.output, "--threads")) << threads.output;
    EXPECT_LT(threads.output.size(), 200u) << threads.output;
    // --help still prints the help and succeeds.
    const CliRun help = cli("render --help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_TRUE(contains(help.output, "Options:"));
}

// Sizes beyond kdar/limits.h name the option (or the scene's Film) and the limit;
// digits that overflow int are no "internal error: stoi".
TEST(CliLimits, ResolutionsBeyondTheLimitsAreRefusedByName) {
    kdar::test::TempDir dir("kdar-limits");
    for (const std::string res : {"99999999999x1", "16777217x1", "20000x20000"}) {
        const CliRun r = cli("render " + kScene + " --res " + res + " --spp 1 -o " + dir.file("a.exr"));
        EXPECT_EQ(r.exitCode, 1) << res << "\n" << r.output;
        EXPECT_TRUE(contains(r.output, "--res " + res)) << r.output;
        EXPECT_TRUE(contains(r.output, "2^28")) << r.output;
        EXPECT_FALSE(contains(r.output, "internal error")) << r.output;
    }
    // The same limits hold for the scene's own Film.
    std::ofstream(dir.file("big.pbrt")) << R"(Film "rgb" "integer xresolution" [65536] "integer yresolution" [65536]
WorldBegin
Shape "sphere" "float radius" [1]
)";
    const CliRun film = cli("render " + dir.file("big.pbrt") + " --spp 1 -o " + dir.file("a.exr"));
    EXPECT_EQ(film.exitCode, 1) << film.output;
    EXPECT_TRUE(contains(film.output, "Film")) << film.output;
    EXPECT_TRUE(contains(film.output, "65536x65536")) << film.output;
    EXPECT_FALSE(fs::exists(dir.file("a.exr")));
}

// The film and --mem are estimated before a render: a 16384² film (32 GiB)
// does not fit 8 GiB, a 320x240 one does.
TEST(CliLimits, MemoryEstimateRefusesAFilmThatDoesNotFit) {
    kdar::SamplerSettings s;
    s.width = 16384;
    s.height = 16384;
    try {
        kdar::checkMemoryEstimate(s, std::uint64_t(8) << 30);
        FAIL() << "expected kdar::Error";
    } catch (const kdar::Error& e) {
        EXPECT_TRUE(contains(e.what(), "16384x16384")) << e.what();
        EXPECT_TRUE(contains(e.what(), "32.0 GiB of film")) << e.what();
        EXPECT_TRUE(contains(e.what(), "8.0 GiB")) << e.what();
    }
    s.width = 320;
    s.height = 240;
    EXPECT_NO_THROW(kdar::checkMemoryEstimate(s, std::uint64_t(8) << 30));
    EXPECT_GT(kdar::availableMemoryBytes(), std::uint64_t(1) << 28);
}

// --mem takes a size as people write it: 64KiB is 65536 bytes (the least
// budget), 64k is 64000 (below it: a usage error naming the range).
TEST(CliLimits, MemTakesSizesWithUnits) {
    kdar::test::TempDir dir("kdar-mem-units");
    const std::string out = " -o " + dir.file("m.exr");
    const CliRun ok = cli("render " + kScene + " --res 8x6 --spp 2 --device cpu --mem 64KiB" + out);
    EXPECT_EQ(ok.exitCode, 0) << ok.output;
    const CliRun mib = cli("render " + kScene + " --res 8x6 --spp 2 --device cpu --mem 1MiB" + out);
    EXPECT_EQ(mib.exitCode, 0) << mib.output;
    const CliRun low = cli("render " + kScene + " --res 8x6 --spp 2 --device cpu --mem 64k" + out);
    EXPECT_EQ(low.exitCode, 1) << low.output;
    EXPECT_TRUE(contains(low.output, "64000")) << low.output;
    EXPECT_TRUE(contains(low.output, "65536")) << low.output;
    const CliRun negative = cli("render " + kScene + " --res 8x6 --spp 2 --device cpu --mem -5MiB" + out);
    EXPECT_EQ(negative.exitCode, 1) << negative.output;
    EXPECT_TRUE(contains(negative.output, "must not be negative")) << negative.output;
}

// --time-budget under a --mem that holds the render it chooses but not a
// 1- or 2-spp kd-tree render (a few spp give stage 1 few samples, so few and
// large subspaces): the pilots go on at more spp instead of failing, and a
// budget too short for more than a few spp renders a pilot's spp (warned).
TEST(CliLimits, TimeBudgetPilotsFitATightMem) {
    kdar::test::TempDir dir("kdar-budget-mem");
    const std::string base = "render " + kScene + " --res 128x128 --device cpu --mem 2MiB -o " + dir.file("t.exr");
    const CliRun twoSpp = cli(base + " --spp 2");
    EXPECT_EQ(twoSpp.exitCode, 1) << "the case needs a 2-spp render that does not fit: " << twoSpp.output;
    const CliRun budget = cli(base + " --time-budget 0.3");
    EXPECT_EQ(budget.exitCode, 0) << budget.output;
    EXPECT_TRUE(contains(budget.output, "time budget 0.3 s")) << budget.output;
    // Far too short: the chosen 1 spp does not fit, the largest pilot's does.
    const CliRun tiny = cli(base + " --time-budget 0.001");
    EXPECT_EQ(tiny.exitCode, 0) << tiny.output;
    EXPECT_TRUE(contains(tiny.output, "spp raised to")) << tiny.output;
}

// An empty path given on purpose is an error, not a silent fallback to the Film filename.
TEST(CliLimits, EmptyOutputPathsAreErrors) {
    kdar::test::TempDir dir("kdar-limits");
    const CliRun o = cli("render " + kScene + " --res 8x6 --spp 1 -o ''");
    EXPECT_EQ(o.exitCode, 1) << o.output;
    EXPECT_TRUE(contains(o.output, "-o ''")) << o.output;
    const CliRun st = cli("render " + kScene + " --res 8x6 --spp 1 -o " + dir.file("a.exr") + " --stats ''");
    EXPECT_EQ(st.exitCode, 1) << st.output;
    EXPECT_TRUE(contains(st.output, "--stats ''")) << st.output;
    EXPECT_FALSE(fs::exists(dir.file("a.exr")));
    EXPECT_FALSE(fs::exists("pinhole_static.exr"));
}

// Radiance overflowing to +Inf: every sampler removes those samples (the image
// is finite), say how many in the summary line and a warning; --strict refuses
// and leaves the existing output untouched.
TEST(CliLimits, NonFiniteSamplesAreRemovedReportedAndRefusedWithStrict) {
    kdar::test::TempDir dir("kdar-limits");
    std::ofstream(dir.file("hot.pbrt")) << kOverflowScene;
    for (const std::string& sampler : kdar::samplerNames()) {
        const std::string out = dir.file(sampler + ".exr");
        const CliRun r = cli("render " + dir.file("hot.pbrt") + " --spp 4 --device cpu --sampler " + sampler + " -o " + out);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        EXPECT_TRUE(contains(r.output, "non-finite samples removed")) << r.output;
        EXPECT_TRUE(contains(r.output, "kdar: warning:")) << r.output;
        const kdar::Image img = kdar::readExr(out);
        for (float v : img.rgb) ASSERT_TRUE(std::isfinite(v)) << sampler;

        std::ofstream(dir.file("keep.exr")) << "precious";
        const CliRun strict = cli("render " + dir.file("hot.pbrt") + " --spp 4 --device cpu --strict --sampler " +
                                  sampler + " -o " + dir.file("keep.exr"));
        EXPECT_EQ(strict.exitCode, 1) << strict.output;
        EXPECT_TRUE(contains(strict.output, "non-finite radiance")) << strict.output;
        EXPECT_TRUE(kdar::test::readBytes(dir.file("keep.exr")) == "precious") << sampler << ": the existing output was replaced";
    }
    // hot.pbrt, keep.exr and one image per sampler: no temp files.
    EXPECT_EQ(dir.entries().size(), 2u + kdar::samplerNames().size());
}

// --tracer chooses the CPU tracer: named with a Vulkan device it would be
// ignored, so it is an error naming both options.
TEST(CliLimits, ATracerNamedForAVulkanDeviceIsRefused) {
    const CliRun r = cli("render " + kScene + " --device lavapipe --tracer embree --res 8x6 --spp 1 -o /tmp/never.exr");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_TRUE(contains(r.output, "--tracer embree")) << r.output;
    EXPECT_TRUE(contains(r.output, "--device lavapipe")) << r.output;
    EXPECT_FALSE(fs::exists("/tmp/never.exr"));
}
