// mdas_sampler.h — the mdas baseline in its two parts (mdas_sampler.cpp):
// adaptive sampling into one kd-tree, then box reconstruction. renderMdas
// (kdar/sampler.h) is the two in a row; tests look at the samples between.
#pragma once

#include <cstdint>
#include <vector>

#include "kdar/sampler.h"
#include "sampler/mdas_tree.h"

namespace kdar::mdas {

struct Sampled {
    Tree tree;
    std::vector<float> rgb;         // 3 per sample, non-finite radiance zeroed
    uint64_t initial = 0, nonFinite = 0;
    uint64_t firstNonFinite = 0;    // its sample index
    std::size_t workBytes = 0;      // the heap at its peak and the evaluation buffer
    double initialSeconds = 0.0, adaptiveSeconds = 0.0;
};

// Spends exactly W·H·spp samples of f (throws kdar::Error on bad settings).
Sampled sample(const Integrand& f, const SamplerSettings& s);

// The image: each leaf's mean over the pixel footprints it covers; AOVs "spp"
// (samples per pixel) and "weight" (Σ of the leaves' shares: 1 up to rounding).
Image reconstruct(const Sampled& m, int width, int height, int ix, int iy);

}  // namespace kdar::mdas
