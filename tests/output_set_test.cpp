// output_set_test.cpp — the outputs of one run are committed together or not
// at all (OutputSet), temp files go away on SIGTERM, and a temp file is never
// opened through a planted symlink (docs/output.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "film/output_file.h"
#include "kdar/error.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::readBytes;
using kdar::test::TempDir;
namespace fs = std::filesystem;

namespace {

void writeBytes(const std::string& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

void put(AtomicOutput& o, const std::string& text) { o.writeAll(text.data(), text.size()); }

}  // namespace

TEST(OutputSet, CommitsEveryOutputAndLeavesNothingElse) {
    TempDir dir("kdar-outset");
    writeBytes(dir.file("a.exr"), "old a");
    {
        OutputSet set;
        put(set.add(dir.file("a.exr")), "new a");
        put(set.add(dir.file("b.png")), "new b");
        set.commit();
    }
    EXPECT_EQ(readBytes(dir.file("a.exr")), "new a");
    EXPECT_EQ(readBytes(dir.file("b.png")), "new b");
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.exr", "b.png"}));
}

// The third output cannot be renamed into place (a directory appeared at its
// path after the checks): the first two are put back as they were, an output
// that did not exist before is gone again, and no temp or backup file remains.
TEST(OutputSet, AFailedRenamePutsBackTheOutputsAlreadyReplaced) {
    TempDir dir("kdar-outset");
    writeBytes(dir.file("a.exr"), "old a");
    {
        OutputSet set;
        put(set.add(dir.file("a.exr")), "new a");
        put(set.add(dir.file("new.png")), "new png");
        put(set.add(dir.file("c.json")), "new c");
        fs::create_directory(dir.file("c.json"));
        fs::create_directory(dir.file("c.json") + "/occupied");  // rename(2) cannot replace a non-empty directory
        EXPECT_THROW(set.commit(), Error);
    }
    EXPECT_EQ(readBytes(dir.file("a.exr")), "old a");
    EXPECT_FALSE(fs::exists(dir.file("new.png")));
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.exr", "c.json"}));
}

TEST(OutputSet, DestroyedWithoutCommitLeavesTargetsAsTheyWere) {
    TempDir dir("kdar-outset");
    writeBytes(dir.file("a.exr"), "old a");
    {
        OutputSet set;
        put(set.add(dir.file("a.exr")), "new a");
        put(set.add(dir.file("b.png")), "new b");
    }
    EXPECT_EQ(readBytes(dir.file("a.exr")), "old a");
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.exr"}));
}

// A child process holding two temp files is killed by SIGTERM: the temp files
// are gone, the existing target is intact, and the child still died of SIGTERM.
TEST(OutputSet, TempFilesAreRemovedOnSigterm) {
    TempDir dir("kdar-outset");
    writeBytes(dir.file("a.exr"), "old a");
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        OutputSet set;
        put(set.add(dir.file("a.exr")), "half written");
        put(set.add(dir.file("b.png")), "half written");
        ::kill(::getpid(), SIGTERM);
        ::_exit(0);  // not reached: SIGTERM's default action ends the process
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    EXPECT_EQ(readBytes(dir.file("a.exr")), "old a");
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.exr"}));
}

// Symlinks planted at the temp names a writer might pick (the old stats writer
// used "<path>.tmp-<pid>"; AtomicOutput uses "<path>.tmp-<pid>-<n>") are never
// followed: the file they point at is untouched.
TEST(OutputSet, APlantedSymlinkAtATempNameIsNeverFollowed) {
    TempDir dir("kdar-outset");
    writeBytes(dir.file("victim"), "precious");
    const std::string target = dir.file("stats.json");
    const std::string stem = target + ".tmp-" + std::to_string(::getpid());
    fs::create_symlink(dir.file("victim"), stem);
    for (int n = 0; n < 50; ++n) fs::create_symlink(dir.file("victim"), stem + "-" + std::to_string(n));
    try {
        writeTextFile(target, "{}\n");
        EXPECT_EQ(readBytes(target), "{}\n");
    } catch (const Error& e) {
        ADD_FAILURE() << e.what();
    }
    EXPECT_EQ(readBytes(dir.file("victim")), "precious");
}
