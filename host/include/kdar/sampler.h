// sampler.h — the library entry point: sample an integrand over a W × H image.
//
// A C++ program can run any sampler on its own Integrand (integrand.h) without a
// scene file; the CLI wraps scenes into an Integrand and calls the same functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "kdar/image.h"
#include "kdar/integrand.h"
#include "kdar/stats.h"

namespace kdar {

// How the kd-tree sampler turns its samples into pixels (docs/sampler.md, "Reconstruction").
enum class Reconstruction {
    Density,  // each sample weighted by its leaf's volume per sample, only in its own pixel
    Cells,    // the paper's Eq. 10: one cell per sample, splatted over its footprint
};

struct SamplerSettings {
    int width = 64;
    int height = 64;
    int spp = 16;                 // NT = width · height · spp samples in total
    std::uint32_t seed = 0;
    int threads = 0;              // CPU workers, 0 = all cores

    // kd-tree sampler (DESIGN.md §3–§4); ignored by the random sampler.
    double omega = 0.0;           // ω of Eq. 1 (0: NI = 1 % of NT, the measured best: docs/sampler.md)
    int u0 = 512;                 // UΩ: max samples per stage-1 leaf
    int u2 = 8;                   // UΩ₂: max samples per stage-2 leaf
    // K darts per subspace per round; 0: chosen by the plan (kd_plan.cpp
    // autoDarts: enough that a round's throw and trace dispatches hold 16384
    // darts, with one try, where the image and sample hash do not depend on K).
    int darts = 0;
    std::size_t memBytes = std::size_t(256) << 20;  // --mem: memory budget
    // A --mem too small for the kd-tree's plan: plan again at larger budgets
    // (stage 1 each time) to name one that is enough in the error. Off where the
    // caller retries with fewer spp itself (--time-budget) and reads no message.
    bool findEnoughMem = true;
    float rho = 0.6f;             // Poisson radius factor ρ
    float imageScale = 0.0f;      // s of DESIGN §2; 0 = choose by scene dims
    int dartTries = 1;            // T: Poisson tries before the best candidate is taken (1: uniform in the stratum)
    int knn = 0;                  // noise removal group size, 0 = off (docs/sampler.md: it removes thin features)
    float outlierTau = 8.0f;      // noise removal threshold τ
    bool borderExtension = true;  // DESIGN §3 stage 2.1
    Reconstruction reconstruction = Reconstruction::Density;
    int generations = 1;          // G: stage-2 dart generations (generation.h; 1 = adapt to stage 1 only, the default: docs/sampler.md)
    float adaptivity = 0.5f;      // share of each generation's darts placed by error, the rest by volume (0: stratified)
    // Stage 2 in two generations, the second steered by each pixel's neighbours
    // (shaders/kdtree/steer.h; docs/sampler.md, "Steering"), where the darts go
    // straight to their pixels (kd_config.h steeredStage2); false: one generation
    // planned from stage 1 alone (--no-steer).
    bool steer = true;
    bool validate = false;        // run the tree validator between stages
    // Accuracy shadow (kdar/accuracy.h): recompute each stage's key quantities in
    // double and report the float path's error per stage in RenderStats::accuracy.
    // CPU reference only (renderKdTree refuses another backend); the image and
    // every sample stay bit-identical to a render without it.
    bool accuracyShadow = false;
    int waveSubspaces = 0;        // most subspaces per stage-2 wave, 0 = from memBytes only

    // Called from worker threads with the fraction done (0..1), monotone per
    // call site; may be empty. Must be cheap and thread-safe.
    std::function<void(double)> progress;

    // Scene facts the error metric may use (Eq. 7–8); zero when unknown.
    float lensRadius = 0.0f;
    float focalDistance = 0.0f;
    float pixelsPerTangent = 0.0f;  // image pixels per unit of tan(angle) on the image plane, W / (2 tan(fov_x/2))
};

// The range of SamplerSettings::imageScale besides 0 (docs/limits.md).
constexpr float kMinImageScale = 1.0f / 1024.0f, kMaxImageScale = 1024.0f;

struct RenderResult {
    Image image;   // RGB + AOVs ("spp", "weight", and per sampler: "subspace", "error")
    RenderStats stats;
};

// The pixel samplers: spp samples per pixel, each pixel the box-filtered mean of
// its finite samples; they differ only in where the samples lie.
// Independent uniform samples: the baseline and the reference renderer.
RenderResult renderRandom(const Integrand& f, const SamplerSettings& settings);
// Owen-scrambled Sobol over all D dimensions (a (0,m,2)-net in x y at spp = 2^m).
RenderResult renderSobol(const Integrand& f, const SamplerSettings& settings);
// Jittered strata per dimension group (x y, t, u v, ls lt), padded by a random
// permutation per pixel and group.
RenderResult renderStratified(const Integrand& f, const SamplerSettings& settings);
// Image-plane adaptive (Mitchell 1987): spp/4 Sobol samples per pixel, the
// rest on pixels of high neighbourhood contrast. Biased where the base rate
// misses a feature (docs/baselines.md).
RenderResult renderMitchell(const Integrand& f, const SamplerSettings& settings);
// Multidimensional adaptive sampling (Hachisuka et al. 2008): one kd-tree over
// the whole space, contrast × volume error, best-candidate samples, median
// splits, box reconstruction; sequential tree work. Biased by design
// (docs/baselines.md).
RenderResult renderMdas(const Integrand& f, const SamplerSettings& settings);

class WaveBackend;       // wave_backend.h
class SubspaceExchange;  // subspace_exchange.h

// The kd-tree parallel adaptive sampler of Liu, Wu and Zheng (2012). Stage 1 and
// the plan run on the CPU with `f`; stage 2 and reconstruction on `backend`
// (default: the CPU reference, darts evaluated by `f`).
RenderResult renderKdTree(const Integrand& f, const SamplerSettings& settings);
RenderResult renderKdTree(const Integrand& f, const SamplerSettings& settings, WaveBackend& backend);
// The same spread over the workers of `exchange`: every worker calls it with the
// same inputs and runs its share of the subspaces on its own backend; worker 0
// returns the image (bitwise the single-worker one) and the figures of all,
// every other worker an empty image and its own figures (stat "worker").
RenderResult renderKdTree(const Integrand& f, const SamplerSettings& settings, WaveBackend& backend,
                          SubspaceExchange& exchange);

// Every sampler by its command-line name, and its CPU-reference render
// function (the kd-tree one on the CPU backend). samplerByName throws an Error
// listing the names for an unknown one.
using SamplerRenderFn = RenderResult (*)(const Integrand&, const SamplerSettings&);
const std::vector<std::string>& samplerNames();  // "kdtree", "random", "sobol", "stratified", "mitchell", "mdas"
SamplerRenderFn samplerByName(const std::string& name);

}  // namespace kdar
