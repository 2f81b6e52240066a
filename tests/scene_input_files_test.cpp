// scene_input_files_test.cpp — hostile scene inputs (issue 12): a FIFO, a
// device, a directory or an oversized file as the scene, an Include or a PLY
// file is refused at once with a message naming the path, instead of blocking
// forever or reading without bound.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "kdar/error.h"
#include "scene/input_file.h"
#include "scene/pbrt_parser.h"
#include "scene_errors.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::expectMentions;
using kdar::test::loadError;
using kdar::test::TempDir;

namespace {



// Without the fix a reader blocks in open() until a writer comes. This opens
// the FIFO for writing after a grace period and closes it, so that such a
// reader sees an empty file and the test fails instead of hanging.
class FifoUnblocker {
public:
    explicit FifoUnblocker(std::string path) : path_(std::move(path)), thread_([this] { run(); }) {}
    ~FifoUnblocker() {
        done_ = true;
        thread_.join();
    }

private:
    void run() {
        auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
        while (!done_ && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        while (!done_) {
            int fd = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK);  // succeeds only with a reader waiting
            if (fd >= 0) ::close(fd);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
    }
    std::string path_;
    std::atomic<bool> done_{false};
    std::thread thread_;
};

std::string makeFifo(const TempDir& dir, const std::string& name) {
    std::string p = dir.file(name);
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return p;
}

// A file of `bytes` that occupies no disk space (the reader must refuse it
// from its size, without reading it).
std::string makeSparse(const TempDir& dir, const std::string& name, std::uint64_t bytes) {
    std::string p = dir.file(name);
    std::ofstream(p).close();
    std::filesystem::resize_file(p, bytes);
    return p;
}

const char* kWorld = "WorldBegin\n";

}  // namespace

TEST(SceneInputFiles, AFifoAsTheSceneIsRefusedWithoutWaiting) {
    TempDir dir;
    std::string fifo = makeFifo(dir, "scene.pbrt");
    FifoUnblocker unblock(fifo);
    auto t0 = std::chrono::steady_clock::now();
    expectMentions(loadError(fifo), {fifo, "FIFO", "not a regular file"});
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
}

TEST(SceneInputFiles, AFifoAsAnIncludeIsRefusedAtTheInclude) {
    TempDir dir;
    std::string fifo = makeFifo(dir, "part.pbrt");
    std::ofstream(dir.file("scene.pbrt")) << kWorld << "Include \"part.pbrt\"\n";
    FifoUnblocker unblock(fifo);
    expectMentions(loadError(dir.file("scene.pbrt")), {dir.file("scene.pbrt") + ":2:1:", fifo, "FIFO"});
}

TEST(SceneInputFiles, AFifoAsAPlyFileIsRefusedAtTheFilename) {
    TempDir dir;
    std::string fifo = makeFifo(dir, "mesh.ply");
    std::ofstream(dir.file("scene.pbrt")) << kWorld << "Shape \"plymesh\" \"string filename\" \"mesh.ply\"\n";
    FifoUnblocker unblock(fifo);
    expectMentions(loadError(dir.file("scene.pbrt")), {dir.file("scene.pbrt") + ":2:17:", "mesh.ply", "FIFO"});
}

TEST(SceneInputFiles, DeviceFilesAreRefused) {
    // /dev/null stands in for /dev/zero here: the same kind of file, but a
    // reader without the check ends at once instead of filling memory
    // (cli_hostile_test runs /dev/zero itself under a memory limit).
    TempDir dir;
    expectMentions(loadError("/dev/null"), {"/dev/null", "character device"});
    std::ofstream(dir.file("inc.pbrt")) << kWorld << "Include \"/dev/null\"\n";
    expectMentions(loadError(dir.file("inc.pbrt")), {"inc.pbrt:2:1:", "/dev/null", "character device"});
    std::ofstream(dir.file("ply.pbrt")) << kWorld << "Shape \"plymesh\" \"string filename\" \"/dev/null\"\n";
    expectMentions(loadError(dir.file("ply.pbrt")), {"ply.pbrt:2:17:", "/dev/null", "character device"});
}

TEST(SceneInputFiles, DirectoriesAreRefused) {
    TempDir dir;
    std::filesystem::create_directory(dir.file("sub"));
    expectMentions(loadError(dir.file("sub")), {dir.file("sub"), "is a directory"});
    std::ofstream(dir.file("inc.pbrt")) << kWorld << "Include \"sub\"\n";
    expectMentions(loadError(dir.file("inc.pbrt")), {"inc.pbrt:2:1:", "is a directory"});
    std::ofstream(dir.file("ply.pbrt")) << kWorld << "Shape \"plymesh\" \"string filename\" \"sub\"\n";
    expectMentions(loadError(dir.file("ply.pbrt")), {"ply.pbrt:2:17:", "is a directory"});
}

TEST(SceneInputFiles, ASceneOverTheTextLimitIsRefusedFromItsSize) {
    TempDir dir;
    std::string big = makeSparse(dir, "big.pbrt", kMaxSceneTextBytes + 1);
    expectMentions(loadError(big), {big, std::to_string(kMaxSceneTextBytes + 1) + " bytes", "1 GiB"});
}

TEST(SceneInputFiles, TheTextLimitCoversTheSceneAndItsIncludesTogether) {
    // Each file alone fits (the Include is exactly the limit), the two do not.
    TempDir dir;
    makeSparse(dir, "part.pbrt", kMaxSceneTextBytes);
    std::ofstream(dir.file("scene.pbrt")) << kWorld << "Include \"part.pbrt\"\n";
    expectMentions(loadError(dir.file("scene.pbrt")), {"scene.pbrt:2:1:", "part.pbrt", "1 GiB", "Includes together"});
}

TEST(SceneInputFiles, APlyFileOverItsLimitIsRefusedFromItsSize) {
    TempDir dir;
    makeSparse(dir, "mesh.ply", kMaxPlyBytes + 1);
    std::ofstream(dir.file("scene.pbrt")) << kWorld << "Shape \"plymesh\" \"string filename\" \"mesh.ply\"\n";
    expectMentions(loadError(dir.file("scene.pbrt")),
                   {"scene.pbrt:2:17:", "mesh.ply", std::to_string(kMaxPlyBytes + 1) + " bytes", "2 GiB"});
}

TEST(SceneInputFiles, RegularFilesWithinTheLimitReadInFull) {
    TempDir dir;
    std::string text(100000, ' ');
    text += "WorldBegin\nShape \"sphere\"\n";
    std::ofstream(dir.file("s.pbrt")) << text;
    std::string out, why;
    ASSERT_TRUE(readInputFile(dir.file("s.pbrt"), text.size(), "the limit", out, why)) << why;
    EXPECT_EQ(out, text);
    EXPECT_FALSE(readInputFile(dir.file("s.pbrt"), text.size() - 1, "the limit", out, why));
    EXPECT_NE(why.find("over the limit"), std::string::npos) << why;
    EXPECT_EQ(loadScene(dir.file("s.pbrt")).shapes.size(), 1u);
}

// Scene::inputFiles lists every file read, in reading order (the key of
// `kdar reference`'s cache): the scene, then each Include and PLY mesh where
// the parser reaches it.
TEST(SceneInputFiles, TheSceneListsEveryFileItWasReadFrom) {
    TempDir dir("kdar-inputs");
    std::ofstream(dir.file("mesh.ply")) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                           "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    std::ofstream(dir.file("part.pbrt")) << "Shape \"plymesh\" \"string filename\" \"mesh.ply\"\n";
    std::ofstream(dir.file("main.pbrt")) << "WorldBegin\nInclude \"part.pbrt\"\nShape \"sphere\"\n";
    const Scene s = loadScene(dir.file("main.pbrt"));
    ASSERT_EQ(s.inputFiles.size(), 3u);
    EXPECT_EQ(std::filesystem::path(s.inputFiles[0]).filename(), "main.pbrt");
    EXPECT_EQ(std::filesystem::path(s.inputFiles[1]).filename(), "part.pbrt");
    EXPECT_EQ(std::filesystem::path(s.inputFiles[2]).filename(), "mesh.ply");
}
