// output_file.h — safe output files: a fail-fast writability check that runs
// before a render, and atomic writes (unique temp file in the target's
// directory, renamed over the target only after a complete, synced write).
//
// Rule (docs/output.md): a failed write never leaves a partial file and never
// modifies an existing file at the target path. Temp files are removed on
// SIGINT, SIGTERM and SIGHUP too (temp_registry.h).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace kdar {

// Throws kdar::Error naming `path` unless a file could be written there: the
// path is not empty, not a directory and not a special file; its directory
// exists and is writable (probed by creating and removing a temp file).
// Never modifies an existing file at `path`.
void checkOutputWritable(const std::string& path);

// One atomic write. The constructor runs checkOutputWritable and creates the
// temp file `target + ".tmp-<pid>-<counter>"` exclusively; the destructor
// removes it unless commit() succeeded. Every failure throws kdar::Error
// "cannot write '<target>': ...".
class AtomicOutput {
public:
    explicit AtomicOutput(const std::string& target);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    int fd() const { return fd_; }
    const std::string& target() const { return target_; }
    const std::string& tempPath() const { return temp_; }

    // Writes all n bytes at the current end of the temp file.
    void writeAll(const void* data, size_t n);
    // fsync, close, rename over the target. After success the temp is gone.
    void commit();
    // The two halves of commit(), for OutputSet: fsync + close; then the rename.
    void finish();
    void publish();
    // Throws kdar::Error("cannot write '<target>': <what>").
    [[noreturn]] void fail(const std::string& what) const;

private:
    std::string target_;
    std::string temp_;
    int fd_ = -1;
    int slot_ = -1;  // temp_registry.h: removed on a terminating signal
    bool committed_ = false;
};

// All outputs of one run, committed together or not at all (docs/output.md):
// each is written to its own temp file; commit() syncs them all, then renames
// them with SIGINT/SIGTERM/SIGHUP held off, and if a rename fails puts back the
// files already replaced (kept as hard-link backups until the end). Destroyed
// without commit(), it leaves no file behind and every target as it was.
class OutputSet {
public:
    OutputSet() = default;
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    // A new output (AtomicOutput's checks); the reference lives as long as the set.
    AtomicOutput& add(const std::string& target);
    void commit();

private:
    std::vector<std::unique_ptr<AtomicOutput>> outputs_;
};

// One text file, atomically (the --stats and bench JSON).
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace kdar
