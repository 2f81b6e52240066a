// input_file.cpp — see input_file.h.
#include "scene/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "scene/gzip_input.h"

namespace kdar {

namespace {

// What a non-regular file is, for the message.
std::string describe(mode_t mode) {
    if (S_ISDIR(mode)) return "it is a directory";
    if (S_ISFIFO(mode)) return "it is a FIFO (named pipe), not a regular file";
    if (S_ISCHR(mode)) return "it is a character device, not a regular file";
    if (S_ISBLK(mode)) return "it is a block device, not a regular file";
    if (S_ISSOCK(mode)) return "it is a socket, not a regular file";
    return "it is not a regular file";
}

struct Fd {
    int fd;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

}  // namespace

std::string formatByteLimit(std::uint64_t bytes) {
    constexpr std::uint64_t GiB = std::uint64_t(1) << 30;
    if (bytes % GiB == 0) return std::to_string(bytes / GiB) + " GiB";
    return std::to_string(bytes) + " bytes";
}

bool readInputFile(const std::string& path, std::uint64_t limit, const std::string& limitName, std::string& out,
                   std::string& why) {
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
    Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
    if (f.fd < 0) {
        why = std::strerror(errno);
        return false;
    }
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) {
        why = std::strerror(errno);
        return false;
    }
    if (!S_ISREG(st.st_mode)) {
        why = describe(st.st_mode);
        return false;
    }
    const std::uint64_t size = std::uint64_t(st.st_size);
    if (size > limit) {
        why = "it is " + std::to_string(size) + " bytes, over " + limitName;
        return false;
    }
    out.assign(size_t(size), '\0');
    size_t got = 0;
    while (got < out.size()) {
        ssize_t n = ::read(f.fd, out.data() + got, out.size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            why = std::strerror(errno);
            return false;
        }
        if (n == 0) break;  // the file shrank since fstat
        got += size_t(n);
    }
    // A file that grew since fstat is read only up to the size checked.
    out.resize(got);
    return true;
}

bool readInput(const std::string& path, std::uint64_t limit, const std::string& limitName, std::string& out,
               std::string& why) {
    if (!readInputFile(path, limit, limitName, out, why)) return false;
    if (!isGzip(out)) return true;
    std::string plain;
    if (!gunzip(out, limit, limitName, plain, why)) {
        why = "the file is gzip-compressed, but " + why;
        return false;
    }
    out = std::move(plain);
    return true;
}

}  // namespace kdar
