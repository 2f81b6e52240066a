// vulkan_multi_device_test.cpp — `kdar render --device LIST`: the kd-tree
// render spread over several Vulkan devices of one process gives the bits of
// one device (docs/scale-out.md). Here the list names lavapipe several times
// (a context each on the CPU's one device): the same code path as several
// GPUs, which CI does not have. Bad lists fail clearly and write nothing.
#include <gtest/gtest.h>

#include <string>

#include "run_cli.h"
#include "temp_dir.h"

using kdar::test::runKdar;
using kdar::test::TempDir;

namespace {
std::string scene(const std::string& name) { return std::string(KDAR_SOURCE_DIR) + "/scenes/" + name; }
}  // namespace

TEST(MultiDevice, SeveralLavapipeContextsGiveTheBitsOfOne) {
    TempDir dir("kdar-multi");
    for (const char* name : {"default.pbrt", "soft_shadows.pbrt"}) {
        const std::string common = "render " + scene(name) + " --res 48x32 --spp 4 ";
        const auto one = runKdar(common + "--device lavapipe -o " + dir.file("one.exr"));
        if (one.exitCode != 0 && one.output.find("lavapipe") != std::string::npos) GTEST_SKIP() << one.output;
        ASSERT_EQ(one.exitCode, 0) << one.output;
        for (const char* list : {"lavapipe,lavapipe", "lavapipe,lavapipe,lavapipe"}) {
            const std::string out = dir.file("many.exr");
            const auto many = runKdar(common + "--device " + list + " -o " + out + " --stats " + out + ".json");
            ASSERT_EQ(many.exitCode, 0) << many.output;
            EXPECT_NE(many.output.find("llvmpipe (LLVM"), std::string::npos);
            EXPECT_NE(many.output.find(" + llvmpipe"), std::string::npos) << "the summary names every device";
            const auto cmp = runKdar("compare --require-identical " + out + " " + dir.file("one.exr"));
            EXPECT_EQ(cmp.exitCode, 0) << name << " on " << list << ":\n" << cmp.output;
            const std::string stats = kdar::test::readBytes(out + ".json");
            EXPECT_NE(stats.find("\"bytes_gathered\""), std::string::npos) << "the workers exchanged shares";
        }
    }
}

TEST(MultiDevice, BadListsAreRefusedAndWriteNothing) {
    TempDir dir("kdar-multi");
    const std::string base = "render " + scene("default.pbrt") + " --res 16x16 -o " + dir.file("out.exr");
    const struct {
        std::string args, says;
    } cases[] = {
        {base + " --spp 2 --device gpu,cpu", "'cpu' cannot be one of several devices"},
        {base + " --device lavapipe,foo", "'foo' cannot be one of several devices"},
        {base + " --device foo", "--device foo: not a device"},
        {base + " --device lavapipe,lavapipe --sampler sobol", "only the kd-tree sampler's subspaces"},
        {base + " --device lavapipe,lavapipe --time-budget 1", "--time-budget's pilots run on one device"},
        {base + " --device lavapipe,lavapipe --tracer shared", "--tracer shared applies to --device cpu"},
        {base + " --device gpu:7", "device 7 of kind gpu"},
        {"crosscheck " + scene("default.pbrt") + " --res 8x8 --spp 1 --device lavapipe,lavapipe",
         "crosscheck compares one Vulkan device"},
    };
    for (const auto& c : cases) {
        const auto r = runKdar(c.args);
        EXPECT_EQ(r.exitCode, 1) << c.args << "\n" << r.output;
        // gpu:7 on a machine without GPUs says there is no GPU at all instead.
        const bool noGpu = r.output.find("no GPU device") != std::string::npos;
        EXPECT_TRUE(r.output.find(c.says) != std::string::npos || (noGpu && c.says.find("gpu") != std::string::npos))
            << c.args << "\n" << r.output;
    }
    EXPECT_TRUE(dir.entries().empty());
}
