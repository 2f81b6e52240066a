// job_settings.h — the sampler settings a RenderJob renders its scene with: the
// scene's resolution, spp and lens, overridden by the job (render_job.cpp).
// Shared by renderScene and `kdar crosscheck`, which must render the same thing.
#pragma once

#include <cstdint>

#include "kdar/render_job.h"
#include "scene/scene.h"

namespace kdar {

// kdar::Error for a non-positive resolution or spp, or a resolution beyond
// kdar/limits.h (whether it came from --res or the scene's Film).
SamplerSettings resolveSettings(const RenderJob& job, const Scene& scene);

// kdar::Error naming the sizes unless the film (kFilmBytesPerPixel per pixel)
// plus the sample budget --mem fit availableBytes: a huge render is refused
// before it allocates, not after a minute of running out of memory.
void checkMemoryEstimate(const SamplerSettings& s, std::uint64_t availableBytes);
// Physical memory, or the address-space limit (ulimit -v) where that is lower.
std::uint64_t availableMemoryBytes();

}  // namespace kdar
