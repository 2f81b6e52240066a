// sampler_rng.h — shaders/rng.h (the counter-based RNG) and shaders/lds.h
// (Sobol points, Owen scrambling) compiled as C++ in
// kdar::shader, for the host-side samplers that place points with it (random,
// stratified, sobol's scrambles). The same namespace as tracer/shader_kernels.h,
// so a translation unit may include both (rng.h's include guard keeps one copy).
#pragma once

#include "cpu_reference/glsl_shim.h"

namespace kdar::shader {
using namespace kdar::glsl;
#include "shaders/rng.h"
#include "shaders/lds.h"
}  // namespace kdar::shader
