// job_settings.h — the sampler settings a RenderJob renders its scene with: the
// scene's resolution, spp and lens, overridden by the job (render_job.cpp).
// Shared by renderScene and `kdar crosscheck`, which must render the same thing.
#pragma once

#include "kdar/render_job.h"
#include "scene/scene.h"

namespace kdar {

// kdar::Error for a non-positive resolution or spp.
SamplerSettings resolveSettings(const RenderJob& job, const Scene& scene);

}  // namespace kdar
