// image_lights.h — pbrt-v4's goniometric and projection lights flattened for
// the tracers: point lights whose intensity is an image over directions. The
// image is read (texture_images.h: OpenEXR, PNG), "power" applied, and the
// light appended to kdarImages in scene_abi.h's layout, which
// shaders/tracer/shading.h (trGoniometricIntensity, trProjectionIntensity)
// looks up.
#pragma once

#include <vector>

#include "scene/scene.h"
#include "tracer/shader_kernels.h"

namespace kdar {

// Throw kdar::Error naming the LightSource and the file for an unreadable
// image, a non-square goniometric one, a negative texel, or a "power" that
// cannot be met (a black image) or overflows.
shader::GpuLight appendGoniometricLight(const Light& l, std::vector<float>& data);
shader::GpuLight appendProjectionLight(const Light& l, std::vector<float>& data);

// Reads every goniometric and projection light's image (the errors
// buildGpuScene would give), for `kdar info`.
void checkImageLights(const Scene& scene);

}  // namespace kdar
