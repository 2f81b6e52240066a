// cmd_reference.cpp — `kdar reference [SCENE]`: the image other renders are
// measured against. A Sobol render (the baseline with the lowest error per
// sample on every bundled scene, docs/benchmarks.md) at 4096 spp by default,
// on the CPU with Embree, with the per-pixel "variance" channel (s²/n of the
// luminance) that says how far the reference itself can be trusted.
//
// Without -o the image goes to a cache beside the kdar binary (the build
// tree: never committed) under a name keyed by the bytes of every file the
// scene reads, the resolution, spp, seed and kdar's version; a second call with the same key
// renders nothing and prints the cached path. stdout is only the path, so
// scripts can write `ref=$(kdar reference scene.pbrt --res 160x120)`.
#include <fmt/format.h>

#include "cli/checks.h"
#include "cli/commands.h"
#include "cli/reference_cache.h"

namespace kdar::cli {

namespace {

int runReference(ReferenceOptions& o) {
    if (o.scene.empty()) o.scene = defaultScenePath();
    fmt::print("{}\n", ensureReference(o));
    return 0;
}

}  // namespace

Runner addReferenceCommand(CLI::App& app) {
    auto o = std::make_shared<ReferenceOptions>();
    CLI::App* cmd = app.add_subcommand(
        "reference", "Render (or find in the cache) a Sobol reference image of a scene, with a variance channel");
    cmd->add_option("scene", o->scene, "pbrt-v4 scene (default: scenes/default.pbrt)");
    cmd->add_option("--res", o->resolution, "WIDTHxHEIGHT (default: the scene's Film)");
    cmd->add_option("--spp", o->spp, "samples per pixel")->capture_default_str();
    cmd->add_option("--seed", o->seed, "scramble seed, 0..4294967295 (keep it apart from the measured renders' seeds)")
        ->check(seed32())
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "CPU worker threads (0 = all cores)");
    cmd->add_option("-o,--output", o->output, "write here instead of the cache");
    cmd->add_option("--cache", o->cacheDir, "cache directory (default: references/ beside the kdar binary)");
    cmd->add_flag("--force", o->force, "render even when the cache has the image");
    return [o] { return runReference(*o); };
}

}  // namespace kdar::cli
