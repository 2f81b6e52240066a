// output_file.cpp — checkOutputWritable, AtomicOutput and OutputSet (POSIX:
// open with O_CREAT | O_EXCL, which never follows a planted symlink; fsync;
// rename(2), which replaces the target atomically; link(2) for the backups).
#include "film/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "film/temp_registry.h"
#include "kdar/error.h"

namespace kdar {
namespace fs = std::filesystem;

namespace {

std::atomic<unsigned> g_counter{0};

[[noreturn]] void cannotWrite(const std::string& path, const std::string& what) {
    throw Error("cannot write '" + path + "': " + what);
}

std::string errnoText(int err) { return std::strerror(err); }

// The directory a relative or absolute path lands in ("." for a bare name).
fs::path directoryOf(const std::string& path) {
    fs::path dir = fs::path(path).parent_path();
    return dir.empty() ? fs::path(".") : dir;
}

// Creates `base + ".tmp-<pid>-<n>"` exclusively; returns the fd or -1 (errno set).
int createUnique(const std::string& base, std::string& name) {
    for (int attempt = 0; attempt < 100; ++attempt) {
        name = base + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_counter++);
        int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    errno = EEXIST;
    return -1;
}

}  // namespace

void checkOutputWritable(const std::string& path) {
    if (path.empty()) throw Error("output path is empty");
    std::error_code ec;
    fs::file_status st = fs::status(path, ec);  // follows symlinks
    if (fs::exists(st)) {
        if (fs::is_directory(st)) cannotWrite(path, "it is a directory");
        if (!fs::is_regular_file(st)) cannotWrite(path, "it exists and is not a regular file");
    }
    fs::path dir = directoryOf(path);
    fs::file_status dst = fs::status(dir, ec);
    if (!fs::exists(dst)) cannotWrite(path, "directory '" + dir.string() + "' does not exist");
    if (!fs::is_directory(dst)) cannotWrite(path, "'" + dir.string() + "' is not a directory");
    std::string probe;
    int fd = createUnique((dir / ".kdar-probe").string(), probe);
    if (fd < 0) {
        cannotWrite(path, "directory '" + dir.string() + "' is not writable: " + errnoText(errno));
    }
    ::close(fd);
    ::unlink(probe.c_str());
}

AtomicOutput::AtomicOutput(const std::string& target) : target_(target) {
    checkOutputWritable(target_);
    fd_ = createUnique(target_, temp_);
    if (fd_ < 0) fail("cannot create temporary file: " + errnoText(errno));
    slot_ = registerTempFile(temp_);
}

AtomicOutput::~AtomicOutput() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
    unregisterTempFile(slot_);
}

void AtomicOutput::writeAll(const void* data, size_t n) {
    if (fd_ < 0) fail("write after close");
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        ssize_t k = ::write(fd_, p, n);
        if (k < 0) {
            if (errno == EINTR) continue;
            fail("write failed: " + errnoText(errno));
        }
        p += k;
        n -= size_t(k);
    }
}

void AtomicOutput::commit() {
    finish();
    SignalsHeld held;  // the temp is registered until the rename is done
    publish();
}

void AtomicOutput::finish() {
    if (fd_ < 0) fail("commit after close");
    if (::fsync(fd_) != 0) fail("fsync failed: " + errnoText(errno));
    int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("close failed: " + errnoText(errno));
}

void AtomicOutput::publish() {
    if (committed_) fail("published twice");
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
        fail("cannot rename temporary file into place: " + errnoText(errno));
    }
    committed_ = true;
    unregisterTempFile(slot_);
    slot_ = -1;
}

AtomicOutput& OutputSet::add(const std::string& target) {
    outputs_.push_back(std::make_unique<AtomicOutput>(target));
    return *outputs_.back();
}

void OutputSet::commit() {
    for (auto& o : outputs_) o->finish();
    SignalsHeld held;
    // A hard link keeps each file about to be replaced, so that a failed rename
    // can put back the ones already done (where the filesystem has no hard
    // links, a failure in the middle can leave the earlier ones replaced).
    std::vector<std::string> backups(outputs_.size());
    for (size_t i = 0; i < outputs_.size(); ++i) {
        const std::string& target = outputs_[i]->target();
        std::string name;
        for (int attempt = 0; attempt < 100 && backups[i].empty(); ++attempt) {
            name = target + ".bak-" + std::to_string(::getpid()) + "-" + std::to_string(g_counter++);
            if (::link(target.c_str(), name.c_str()) == 0) backups[i] = name;
            else if (errno != EEXIST) break;  // no file there (ENOENT), or no hard links here
        }
    }
    auto removeBackups = [&] {
        for (const std::string& b : backups)
            if (!b.empty()) ::unlink(b.c_str());
    };
    for (size_t i = 0; i < outputs_.size(); ++i) {
        try {
            outputs_[i]->publish();
        } catch (...) {
            for (size_t j = i; j-- > 0;) {
                const std::string& target = outputs_[j]->target();
                if (backups[j].empty()) {
                    ::unlink(target.c_str());  // it did not exist before this run
                } else {
                    ::rename(backups[j].c_str(), target.c_str());
                    backups[j].clear();
                }
            }
            removeBackups();
            throw;
        }
    }
    removeBackups();
}

void writeTextFile(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    out.writeAll(text.data(), text.size());
    out.commit();
}

void AtomicOutput::fail(const std::string& what) const { cannotWrite(target_, what); }

}  // namespace kdar
