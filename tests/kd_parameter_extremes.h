// kd_parameter_extremes.h — every kd-tree sampler parameter at both ends of
// its range (docs/limits.md, docs/sampler.md), one list for the CPU extremes
// test (extremes_test.cpp) and the Vulkan one (vulkan_extremes_test.cpp).
#pragma once

#include <functional>
#include <vector>

#include "kdar/sampler.h"

namespace kdar::test {

struct KdParameterExtreme {
    const char* name;
    std::function<void(SamplerSettings&)> set;
};

inline std::vector<KdParameterExtreme> kdParameterExtremes() {
    return {
        {"omega 0", [](SamplerSettings& s) { s.omega = 0.0; }},
        {"omega 1", [](SamplerSettings& s) { s.omega = 1.0; }},
        {"u0 2", [](SamplerSettings& s) { s.u0 = 2; }},
        {"u0 2^20", [](SamplerSettings& s) { s.u0 = 1 << 20; }},
        {"u2 1", [](SamplerSettings& s) { s.u2 = 1; }},
        {"u2 16", [](SamplerSettings& s) { s.u2 = 16; }},
        {"darts 1", [](SamplerSettings& s) { s.darts = 1; }},
        {"darts 1024", [](SamplerSettings& s) { s.darts = 1024; }},
        {"generations 1", [](SamplerSettings& s) { s.generations = 1; }},
        {"generations 8", [](SamplerSettings& s) { s.generations = 8; }},
        {"adaptivity 0", [](SamplerSettings& s) { s.adaptivity = 0.0; }},
        {"adaptivity 1", [](SamplerSettings& s) { s.adaptivity = 1.0; }},
        {"tries 8 rho 0.5", [](SamplerSettings& s) { s.dartTries = 8; s.rho = 0.5; }},
        {"tries 64 rho 0.75", [](SamplerSettings& s) { s.dartTries = 64; s.rho = 0.75; }},
        // ρ = 1 (the library's bound; the CLI keeps the paper's 0.5–0.75):
        // discs this large reject most darts, and the try limit ends the loop.
        {"tries 64 rho 1", [](SamplerSettings& s) { s.dartTries = 64; s.rho = 1.0; }},
        {"knn 2", [](SamplerSettings& s) { s.knn = 2; }},
        {"knn 16", [](SamplerSettings& s) { s.knn = 16; }},
        // Eq. 1's memory term: ω = 1 makes the subspaces small enough for 128 KiB
        // (at the default ω = 0 the largest needs about 230 KiB: refused, naming it).
        {"mem 128 KiB omega 1", [](SamplerSettings& s) { s.memBytes = 1 << 17; s.omega = 1.0; }},
        {"waves of 1", [](SamplerSettings& s) { s.waveSubspaces = 1; }},
        {"cells", [](SamplerSettings& s) { s.reconstruction = Reconstruction::Cells; }},
        {"no border extension", [](SamplerSettings& s) { s.borderExtension = false; }},
        {"image scale 1/1024", [](SamplerSettings& s) { s.imageScale = kMinImageScale; }},
        {"image scale 1024", [](SamplerSettings& s) { s.imageScale = kMaxImageScale; }},
    };
}

}  // namespace kdar::test
