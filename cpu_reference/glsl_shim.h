// glsl_shim.h — GLSL types and the exact built-ins, for compiling shaders/ headers as C++.
//
// Only built-ins with one exact answer are mapped (VULKAN-FACTS.md lists them as
// bit-exact between lavapipe and -O2 -ffp-contract=off C++). Everything else a
// shared header needs is written in shaders/smath.h from these.
#ifndef KDAR_GLSL_SHIM_H
#define KDAR_GLSL_SHIM_H

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>

namespace kdar::glsl {

using uint = std::uint32_t;
using std::int64_t;
using std::uint64_t;
using glm::ivec2;
using glm::ivec3;
using glm::ivec4;
using glm::uvec2;
using glm::uvec3;
using glm::uvec4;
using glm::vec2;
using glm::vec3;
using glm::vec4;
using glm::mat4;

using glm::floatBitsToInt;
using glm::floatBitsToUint;
using glm::intBitsToFloat;
using glm::uintBitsToFloat;

// min/max/clamp/abs of vectors and integers: glm's; the scalar float forms are below.
using glm::abs;
using glm::ceil;
using glm::clamp;
using glm::floor;
using glm::max;
using glm::min;
using glm::sign;
using glm::sqrt;
using glm::trunc;

// Scalar float abs/min/max/clamp as lavapipe computes them (VULKAN-FACTS,
// measured): abs clears the sign bit (abs(-0) = +0; glm's x >= 0 ? x : -x keeps
// -0); min/max return the non-NaN operand and, on ties such as min(+0, -0), the
// second operand (glm returns the first); clamp = min(max(x, lo), hi). The
// kd-tree edge-case tests caught the -0 difference. Vector and integer forms
// stay glm's (the shared code uses them only where no -0 or NaN can reach).
inline float abs(float x) { return std::fabs(x); }
inline float max(float a, float b) {
    if (std::isnan(a)) return b;
    if (std::isnan(b)) return a;
    return a > b ? a : b;
}
inline float min(float a, float b) {
    if (std::isnan(a)) return b;
    if (std::isnan(b)) return a;
    return a < b ? a : b;
}
inline float clamp(float x, float lo, float hi) { return min(max(x, lo), hi); }

inline bool isnan(float x) { return std::isnan(x); }
inline bool isinf(float x) { return std::isinf(x); }

}  // namespace kdar::glsl

#endif
