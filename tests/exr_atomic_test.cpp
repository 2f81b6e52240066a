// exr_atomic_test.cpp — checkOutputWritable and the atomic-write rule: a
// failed write creates nothing, leaves an existing file byte-for-byte intact
// and leaves no temp file behind.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>

#include "film/exr_io.h"
#include "film/output_file.h"
#include "film/png_preview.h"
#include "kdar/error.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::readBytes;
using kdar::test::TempDir;
namespace fs = std::filesystem;

namespace {

void writeBytes(const std::string& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

Image noiseImage(int w, int h) {
    Image img(w, h);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (auto& v : img.rgb) v = u(rng);
    return img;
}

const std::string kOld = "previous render, must survive\n";

}  // namespace

TEST(CheckOutputWritable, AcceptsNewFileAndCreatesNothing) {
    TempDir dir("kdar-exr-at");
    EXPECT_NO_THROW(checkOutputWritable(dir.file("new.exr")));
    EXPECT_TRUE(dir.entries().empty());
}

TEST(CheckOutputWritable, AcceptsExistingFileAndLeavesItIntact) {
    TempDir dir("kdar-exr-at");
    writeBytes(dir.file("old.exr"), kOld);
    EXPECT_NO_THROW(checkOutputWritable(dir.file("old.exr")));
    EXPECT_EQ(readBytes(dir.file("old.exr")), kOld);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"old.exr"});
}

TEST(CheckOutputWritable, RejectsBadPathsNamingThem) {
    TempDir dir("kdar-exr-at");
    writeBytes(dir.file("plain"), kOld);
    const std::string missingDir = dir.file("nope/out.exr");
    const std::string underFile = dir.file("plain/out.exr");
    const std::string isDir = dir.path.string();
    for (const std::string& p : {missingDir, underFile, isDir}) {
        std::string msg = messageOf([&] { checkOutputWritable(p); });
        EXPECT_NE(msg.find(p), std::string::npos) << "path " << p << " message '" << msg << "'";
    }
    EXPECT_NE(messageOf([&] { checkOutputWritable(""); }), "");
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"plain"});
}

TEST(ExrAtomic, NonExistentDirectoryThrowsAndCreatesNothing) {
    TempDir dir("kdar-exr-at");
    const std::string p = dir.file("nope/out.exr");
    std::string msg = messageOf([&] { writeExr(p, noiseImage(4, 4)); });
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(dir.path / "nope"));
    EXPECT_TRUE(dir.entries().empty());
}

TEST(ExrAtomic, InconsistentImageLeavesExistingFileIntact) {
    TempDir dir("kdar-exr-at");
    const std::string p = dir.file("out.exr");
    writeBytes(p, kOld);
    Image bad = noiseImage(4, 4);
    bad.rgb.pop_back();
    EXPECT_NE(messageOf([&] { writeExr(p, bad); }).find(p), std::string::npos);
    Image badAov = noiseImage(4, 4);
    badAov.aovs["spp"] = std::vector<float>(3, 1.0f);
    EXPECT_NE(messageOf([&] { writeExr(p, badAov); }).find("spp"), std::string::npos);
    Image clash = noiseImage(4, 4);
    clash.aov("G");
    EXPECT_THROW(writeExr(p, clash), Error);
    EXPECT_EQ(readBytes(p), kOld);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.exr"});
}

TEST(ExrAtomic, PathThatIsADirectoryThrowsAndLeavesNoTempFile) {
    TempDir dir("kdar-exr-at");
    fs::create_directory(dir.path / "sub.exr");
    const std::string p = dir.file("sub.exr");
    EXPECT_NE(messageOf([&] { writeExr(p, noiseImage(4, 4)); }).find(p), std::string::npos);
    EXPECT_NE(messageOf([&] { writePngPreview(p, noiseImage(4, 4)); }).find(p),
              std::string::npos);
    EXPECT_TRUE(fs::is_directory(dir.path / "sub.exr"));
    EXPECT_TRUE(fs::is_empty(dir.path / "sub.exr"));
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"sub.exr"});
}

// A write that fails half way (file size limit → EFBIG), works even as root.
TEST(ExrAtomic, FailureMidWriteLeavesExistingFileIntactAndNoTempFile) {
    TempDir dir("kdar-exr-at");
    const std::string exr = dir.file("out.exr"), png = dir.file("out.png");
    writeBytes(exr, kOld);
    writeBytes(png, kOld);
    Image img = noiseImage(128, 128);  // ~190 KB of incompressible floats

    rlimit old{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
    auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 4096;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string exrMsg = messageOf([&] { writeExr(exr, img); });
    std::string pngMsg = messageOf([&] { writePngPreview(png, img); });
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, oldHandler);

    EXPECT_NE(exrMsg.find(exr), std::string::npos) << exrMsg;
    EXPECT_NE(pngMsg.find(png), std::string::npos) << pngMsg;
    EXPECT_EQ(readBytes(exr), kOld);
    EXPECT_EQ(readBytes(png), kOld);
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.exr", "out.png"}));
}

TEST(ExrAtomic, SuccessfulWriteReplacesExistingFileAndLeavesNoTempFile) {
    TempDir dir("kdar-exr-at");
    const std::string p = dir.file("out.exr");
    writeBytes(p, kOld);
    Image img = noiseImage(5, 3);
    writeExr(p, img);
    EXPECT_EQ(readExr(p).rgb, img.rgb);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.exr"});
}

TEST(ExrAtomic, RelativePathInCurrentDirectory) {
    TempDir dir("kdar-exr-at");
    const fs::path cwd = fs::current_path();
    fs::current_path(dir.path);
    EXPECT_NO_THROW(checkOutputWritable("rel.exr"));
    EXPECT_NO_THROW(writeExr("rel.exr", noiseImage(2, 2)));
    fs::current_path(cwd);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"rel.exr"});
}
