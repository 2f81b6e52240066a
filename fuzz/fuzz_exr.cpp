// fuzz_exr.cpp — libFuzzer target: readExr, the EXR reader behind
// `kdar compare`.
//
// readExr takes a path (it checks the file before OpenEXR opens it), so each
// input is written to one file and read from there. That file is a memfd,
// named by /proc/self/fd/N: writing an input to a disk file cost more than
// reading it (on an ext4 mounted with discard, each truncation waited for the
// device), and it is the same regular file to readExr. Where memfd_create or
// /proc is missing, the file is input.exr in the private directory.
// The oracle: an Image, or kdar::Error "cannot read '<path>': ...". OpenEXR
// itself comes from Debian without coverage instrumentation, so libFuzzer is
// guided by kdar's side only; ASan still sees OpenEXR's heap through its
// malloc, and every exception it throws must arrive as kdar::Error.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "film/exr_io.h"
#include "fuzz_support.h"
#include "kdar/error.h"

namespace {
std::string g_path;
int g_fd = -1;  // the memfd, or -1 when inputs go to a file in the private directory
// readExr's bound on the data window. The image grows as strips decode, so
// the bound does not size an allocation; it is smaller than kMaxImagePixels
// because OpenEXR's own line buffers are sized from the window's width.
constexpr std::uint64_t kMaxFuzzPixels = std::uint64_t(1) << 16;

void writeInput(const std::uint8_t* data, std::size_t size) {
    if (g_fd < 0) {
        kdar::fuzz::writeFile(g_path, std::string(reinterpret_cast<const char*>(data), size));
        return;
    }
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::pwrite(g_fd, data + done, size - done, off_t(done));
        if (n <= 0) {
            std::perror("kdar fuzz: pwrite");
            std::abort();
        }
        done += std::size_t(n);
    }
    if (::ftruncate(g_fd, off_t(size)) != 0) {
        std::perror("kdar fuzz: ftruncate");
        std::abort();
    }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_fd = ::memfd_create("input.exr", MFD_CLOEXEC);
    if (g_fd >= 0) {
        g_path = "/proc/self/fd/" + std::to_string(g_fd);
        if (::access(g_path.c_str(), R_OK | W_OK) != 0) {
            ::close(g_fd);
            g_fd = -1;
        }
    }
    if (g_fd < 0) g_path = kdar::fuzz::privateDir() + "/input.exr";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    writeInput(data, size);
    try {
        kdar::ExrMetadata metadata;
        const kdar::Image img = kdar::readExr(g_path, &metadata, kMaxFuzzPixels);
        if (img.rgb.size() != img.pixelCount() * 3) kdar::fuzz::reject("rgb size mismatch", "Image is consistent");
        for (const auto& [name, values] : img.aovs)
            if (values.size() != img.pixelCount()) kdar::fuzz::reject("aov size mismatch: " + name, "Image is consistent");
    } catch (const kdar::Error& e) {
        kdar::fuzz::requirePrefix(e.what(), "cannot read '" + g_path + "': ", "an EXR error names the file");
    }
    return 0;
}
