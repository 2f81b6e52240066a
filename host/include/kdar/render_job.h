// render_job.h — render a scene file end to end: load, choose the render
// space, build the tracer, run a sampler, and report per-stage times. The CLI,
// the benchmark and the tests all render through this one function.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kdar/render_space.h"
#include "kdar/sampler.h"

namespace kdar {

class SubspaceExchange;  // subspace_exchange.h

enum class SamplerKind { KdTree, Random, Sobol, Stratified, Mitchell, Mdas };
enum class TracerChoice { Shared, Embree };
enum class DeviceChoice { Auto, Gpu, Lavapipe, Cpu };

// One of several Vulkan devices of a render (--device gpu,gpu / all /
// lavapipe,lavapipe): its kind and which of that kind (docs/scale-out.md).
struct DeviceSlot {
    DeviceChoice kind = DeviceChoice::Gpu;
    unsigned ordinal = 0;
};

struct RenderJob {
    std::string scenePath;
    bool strict = false;                 // approximated scene features and non-finite samples become errors
    SamplerKind sampler = SamplerKind::KdTree;
    TracerChoice tracer = TracerChoice::Embree;
    DeviceChoice device = DeviceChoice::Auto;
    // Several Vulkan devices in one process: the kd-tree sampler's subspaces
    // spread over them (`device` is then ignored). Empty: `device` alone.
    std::vector<DeviceSlot> devices;
    // Overrides of the scene file; unset = the scene's value.
    std::optional<int> width, height, spp;
    // The whole render (load to image, writing aside) should take about this
    // long: spp is then chosen from a pilot render (docs/time-budget.md), and
    // `spp` must be unset.
    std::optional<double> timeBudgetSeconds;
    SamplerSettings settings;            // width/height/spp are filled from scene + overrides
    // Called after the scene is parsed, before any sampling, with the scene's
    // Film "filename": the CLI checks the output path here so that a bad path
    // fails before minutes of rendering.
    std::function<void(const std::string& filmFilename)> onSceneLoaded;
    // A distributed render (mpirun; docs/scale-out.md): the kd-tree sampler's
    // subspaces spread over the exchange's workers; only worker 0's outcome
    // holds the image. Other samplers and --time-budget are refused with it.
    SubspaceExchange* exchange = nullptr;
};

struct RenderOutcome {
    RenderResult result;
    RenderSpace space;
    std::string deviceUsed;              // "cpu", or the Vulkan device's name
    std::string notice;                  // e.g. why auto fell back to the CPU
    std::string integratorNote;          // a scene without an Integrator: what kdar renders instead of pbrt
    std::vector<std::string> warnings;   // e.g. non-finite samples removed (--strict: an error instead)
    std::vector<std::string> approximations;  // from the scene parser
    size_t triangles = 0;
    int maxDepth = 1;                      // path vertices shaded (1: direct lighting; docs/tracers.md)
    std::string outputHint;              // the scene's Film "filename"
    SamplerSettings settings;            // as rendered: the scene's values with the job's overrides
};

// Throws kdar::Error for bad input; nothing is written to disk here.
RenderOutcome renderScene(const RenderJob& job);

// The spp that fits what is left of a time budget: a pilot took pilotSeconds
// of sampling at pilotSpp, `elapsed` seconds of the budget are spent; the
// sampling time is taken as linear in spp (or, with nLogNPixels = P > 0, as
// spp·log2(spp·P), the kd-tree's) and `margin` of the rest is used. At least
// 1, at most 2^31 − 1.
int sppForTimeBudget(double budgetSeconds, double elapsedSeconds, double pilotSeconds, int pilotSpp,
                     double margin = 0.9, double nLogNPixels = 0.0);

const char* samplerName(SamplerKind k);
const char* deviceName(DeviceChoice d);
// The inverses of the two names: nullopt for a name that is no sampler; Auto
// for "auto" and anything that is not another device's name.
std::optional<SamplerKind> samplerKindByName(const std::string& name);
DeviceChoice deviceByName(const std::string& name);

}  // namespace kdar
