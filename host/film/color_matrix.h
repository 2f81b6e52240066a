// color_matrix.h — a 3×3 colour transform of a finished image's RGB (pbrt-v4's
// outputRGBFromSensorRGB: the film's white balance). Host-only, after the
// samplers on every device, so the devices' images stay comparable bit for bit
// before it and equal after it.
#pragma once

#include <glm/glm.hpp>

#include "kdar/image.h"

namespace kdar {

// rgb ← m · rgb per pixel (each product summed in double, rounded once);
// values below FLT_MIN become 0, as every sampler leaves its image.
void applyColorMatrix(Image& image, const glm::mat3& m);

}  // namespace kdar
