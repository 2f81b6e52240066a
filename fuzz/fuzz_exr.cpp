// fuzz_exr.cpp — libFuzzer target: readExr, the EXR reader behind
// `kdar compare`.
//
// readExr takes a path (it checks the file before OpenEXR opens it), so each
// input is written to one file in the private directory and read from there.
// The oracle: an Image, or kdar::Error "cannot read '<path>': ...". OpenEXR
// itself comes from Debian without coverage instrumentation, so libFuzzer is
// guided by kdar's side only; ASan still sees OpenEXR's heap through its
// malloc, and every exception it throws must arrive as kdar::Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include "film/exr_io.h"
#include "fuzz_support.h"
#include "kdar/error.h"

namespace {
std::string g_path;
constexpr std::uint64_t kMaxFuzzPixels = std::uint64_t(1) << 16;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_path = kdar::fuzz::privateDir() + "/input.exr";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    kdar::fuzz::writeFile(g_path, std::string(reinterpret_cast<const char*>(data), size));
    try {
        kdar::ExrMetadata metadata;
        // A few hundred bytes may declare a 2^28-pixel data window, which
        // readExr allocates before reading a pixel (3 GiB: over libFuzzer's
        // memory limit). The check is the same below a smaller bound.
        const kdar::Image img = kdar::readExr(g_path, &metadata, kMaxFuzzPixels);
        if (img.rgb.size() != img.pixelCount() * 3) kdar::fuzz::reject("rgb size mismatch", "Image is consistent");
    } catch (const kdar::Error& e) {
        kdar::fuzz::requirePrefix(e.what(), "cannot read '" + g_path + "': ", "an EXR error names the file");
    }
    return 0;
}
