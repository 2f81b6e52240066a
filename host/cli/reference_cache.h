// reference_cache.h — the reference images renders are measured against: a
// Sobol render (CPU, Embree) cached beside the kdar binary under a key of the
// bytes of every file the scene reads, the resolution, spp, seed and kdar's
// version. `kdar reference` and `kdar bench --grid` both get them here.
#pragma once

#include <cstdint>
#include <string>

namespace kdar::cli {

struct ReferenceOptions {
    std::string scene;
    std::string resolution;  // "" = the scene's Film
    int spp = 4096;
    uint32_t seed = 999999;
    int threads = 0;
    std::string output;      // "" = the cache
    std::string cacheDir;    // "" = references/ beside the binary
    bool force = false;      // render even when the cache has it
};

// The cache file for these options (the scene is parsed for its input files).
std::string referenceCachePath(const ReferenceOptions& o);

// The reference's path: the cached image when there is one (and !o.force),
// else renders it there (or to o.output) first, with the summary line and
// warnings on stderr. Throws kdar::Error for bad input.
std::string ensureReference(const ReferenceOptions& o);

}  // namespace kdar::cli
