// reference_cache.cpp — see reference_cache.h.
#include "cli/reference_cache.h"

#include <chrono>
#include <cstdint>
#include <filesystem>

#include <fmt/format.h>

#include "cli/job_options.h"
#include "cli/report.h"
#include "film/exr_io.h"
#include "film/output_file.h"
#include "kdar/error.h"
#include "kdar/render_job.h"
#include "scene/input_file.h"
#include "scene/pbrt_parser.h"

namespace kdar::cli {

namespace {

uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    return h;
}

// A file the scene was read from, read again for the key with the same checks
// and limit as the parser's (scene/input_file.h; a PLY's 2 GiB is the larger).
std::string readWhole(const std::string& path) {
    std::string bytes, why;
    if (!readInputFile(path, kMaxPlyBytes, formatByteLimit(kMaxPlyBytes), bytes, why))
        throw Error(fmt::format("{}: {}", path, why));
    return bytes;
}

std::string defaultCacheDir() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ((ec ? std::filesystem::current_path() : exe.parent_path()) / "references").string();
}

}  // namespace

// <stem>-<res>-<spp>spp-s<seed>-<key>.exr. The key covers what decides the
// pixels: the bytes of every file the scene reads (the scene, its Includes and
// PLY meshes, found by parsing it), the options, kdar's version and a hash of
// the sources that decide pixels (KDAR_PIXEL_CODE_HASH, host/CMakeLists.txt).
std::string referenceCachePath(const ReferenceOptions& o) {
    const std::string res = o.resolution.empty() ? "film" : o.resolution;
    uint64_t h = 1469598103934665603ull;
    // Bytes only, in reading order: the same scene named from another directory
    // (./s.pbrt, /abs/s.pbrt) is the same reference.
    for (const std::string& file : loadScene(o.scene).inputFiles) {
        const std::string bytes = readWhole(file);
        h = fnv1a(std::to_string(bytes.size()) + "|" + bytes, h);
    }
    h = fnv1a(fmt::format("|{}|{}|{}|{}|{}", res, o.spp, o.seed, KDAR_VERSION, KDAR_PIXEL_CODE_HASH), h);
    const std::string dir = o.cacheDir.empty() ? defaultCacheDir() : o.cacheDir;
    return (std::filesystem::path(dir) /
            fmt::format("{}-{}-{}spp-s{}-{:016x}.exr", std::filesystem::path(o.scene).stem().string(), res, o.spp,
                        o.seed, h))
        .string();
}

std::string ensureReference(const ReferenceOptions& o) {
    if (o.spp < 1) throw Error(fmt::format("--spp {}: must be at least 1", o.spp));
    const bool cached = o.output.empty();
    const std::string path = cached ? referenceCachePath(o) : o.output;
    std::error_code ec;
    if (cached && !o.force && std::filesystem::is_regular_file(path, ec)) {
        fmt::print(stderr, "kdar: reference cached: {}\n", path);
        return path;
    }
    if (cached) std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
    if (ec) throw Error(fmt::format("cannot create the reference cache {}: {}", std::filesystem::path(path).parent_path().string(), ec.message()));

    RenderJob job;
    job.scenePath = o.scene;
    job.sampler = SamplerKind::Sobol;
    job.device = DeviceChoice::Cpu;
    job.tracer = TracerChoice::Embree;
    job.spp = o.spp;
    if (!o.resolution.empty()) {
        const auto [w, h] = parseResolution(o.resolution, "--res");
        job.width = w;
        job.height = h;
    }
    job.settings.seed = o.seed;
    job.settings.threads = o.threads;
    job.onSceneLoaded = [&](const std::string&) { checkOutputWritable(path); };
    const auto t0 = std::chrono::steady_clock::now();
    RenderOutcome outcome = renderScene(job);
    for (const std::string& a : outcome.approximations) fmt::print(stderr, "kdar: warning: approximated: {}\n", a);
    const SamplerSettings& st = outcome.settings;
    writeExr(path, outcome.result.image, ExrPixelType::Float,
             {{"kdar:sampler", "sobol"},
              {"kdar:reference", "yes"},
              {"kdar:spp", std::to_string(st.spp)},
              {"kdar:resolution", fmt::format("{}x{}", st.width, st.height)},
              {"kdar:scene", o.scene},
              {"kdar:seed", std::to_string(o.seed)},
              {"kdar:device", outcome.deviceUsed}});
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print(stderr, "{}\n", summaryLine(job, outcome, total));
    for (const std::string& w : outcome.warnings) fmt::print(stderr, "kdar: warning: {}\n", w);
    return path;
}

}  // namespace kdar::cli
