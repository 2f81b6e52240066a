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

// min/max/clamp: GLSL and glm agree for non-NaN inputs; shared code keeps NaN out
// (VULKAN-FACTS.md: lavapipe returns the non-NaN operand).
using glm::abs;
using glm::ceil;
using glm::clamp;
using glm::floor;
using glm::max;
using glm::min;
using glm::sign;
using glm::sqrt;
using glm::trunc;

inline bool isnan(float x) { return std::isnan(x); }
inline bool isinf(float x) { return std::isinf(x); }

}  // namespace kdar::glsl

#endif
