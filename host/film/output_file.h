// output_file.h — safe output files: a fail-fast writability check that runs
// before a render, and atomic writes (unique temp file in the target's
// directory, renamed over the target only after a complete, synced write).
//
// Rule (docs/output.md): a failed write never leaves a partial file and never
// modifies an existing file at the target path.
#pragma once

#include <cstddef>
#include <string>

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
    // Throws kdar::Error("cannot write '<target>': <what>").
    [[noreturn]] void fail(const std::string& what) const;

private:
    std::string target_;
    std::string temp_;
    int fd_ = -1;
    bool committed_ = false;
};

}  // namespace kdar
