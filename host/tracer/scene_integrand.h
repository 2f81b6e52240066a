// scene_integrand.h — a Scene as a kdar::Integrand: sample → camera ray → first
// hit → direct lighting (shaders/tracer/shading.h), traced by the shared BVH
// tracer or by Embree. Both run the same shading code on the same GpuScene.
#pragma once

#include <cstdint>
#include <memory>

#include "kdar/integrand.h"
#include "kdar/render_space.h"
#include "scene/scene.h"

namespace kdar {

enum class TracerKind { Shared, Embree };

// width × height: the image the sampler renders (velocity is in its pixels).
// seed: the counter-based hash's seed for light picking / environment directions.
std::unique_ptr<Integrand> makeSceneIntegrand(const Scene& scene, const RenderSpace& space, TracerKind kind,
                                              int width, int height, std::uint32_t seed = 0);

}  // namespace kdar
