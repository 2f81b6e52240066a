// render_scene_text.h — a pbrt-v4 scene given as text, rendered by the random
// sampler through one of the CPU tracers: what the tracer tests compare with
// their closed forms. `sceneName` is the file name parse errors and relative
// paths (textures, maps) are resolved against.
#pragma once

#include <cstdint>
#include <string>

#include "kdar/sampler.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"

namespace kdar::test {

inline RenderResult renderSceneText(const std::string& text, const std::string& sceneName, int width, int height,
                                    int spp, TracerKind tracer, std::uint32_t seed) {
    const Scene scene = parseSceneString(text, sceneName);
    SamplerSettings s;
    s.width = width;
    s.height = height;
    s.spp = spp;
    s.seed = seed;
    const auto f = makeSceneIntegrand(scene, deriveRenderSpace(scene), tracer, s.width, s.height, s.seed);
    return renderRandom(*f, s);
}

}  // namespace kdar::test
