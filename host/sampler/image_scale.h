// image_scale.h — the default scale s of the image dimensions in the samplers'
// scaled units (DESIGN §2: x spans s·W, y spans s·H, every other dimension 1),
// shared by the kd-tree sampler and the mdas baseline so that both measure alike.
#pragma once

#include "kdar/render_space.h"

namespace kdar::sampler {

// Chosen by measurement (kd_config.cpp, docs/sampler.md "Image scale"):
// 1/4 in a motion-only space (x y t), else 1.
float defaultImageScale(const RenderSpace& space);

}  // namespace kdar::sampler
