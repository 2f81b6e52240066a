// transform.h — pbrt-style transform building blocks and the motion rule.
//
// scene.h declares decompose() and interpolate(); this header adds the pieces a
// tracer needs to evaluate the same rule itself (e.g. on the GPU from uploaded
// decompositions) and the matrices the parser builds for pbrt's directives.
// Matrices are glm (column-major, column vectors: p' = M p), like pbrt's math.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace kdar {

// T · R · S back to a matrix.
glm::mat4 compose(const DecomposedTransform& d);

// The motion rule at fraction t ∈ [0,1]: T and S by a*(1-t) + b*t, R by nlerp on
// the shortest arc (q1 negated when dot(q0, q1) < 0).
DecomposedTransform lerpDecomposed(const DecomposedTransform& a, const DecomposedTransform& b, float t);

// pbrt-v4's transforms (angles in degrees, axis normalised by the function).
glm::mat4 pbrtTranslate(const glm::vec3& d);
glm::mat4 pbrtScale(const glm::vec3& s);
glm::mat4 pbrtRotate(float degrees, const glm::vec3& axis);  // axis must be non-zero
// pbrt's LookAt: the camera-from-world matrix. Returns false (m untouched) when
// `up` is parallel to the view direction or eye == look.
bool pbrtLookAt(const glm::vec3& eye, const glm::vec3& look, const glm::vec3& up, glm::mat4& m);

// Why a shape cannot be placed by `at`, or "" when it can. Every shape is an
// instance that tracers enter through the inverse transform, so the linear
// part must be invertible, with a finite float inverse, at every time of the
// motion: a singular matrix (Scale 0 1 1) or a motion whose scale passes
// through zero (a mirror flip from start to end) gave rays of inf/NaN, which
// Embree aborts on. Checked at the ends and at 64 steps between them.
std::string whyNotPlaceable(const AnimatedTransform& at);

// The largest |world coordinate| of the object-space box [lo, hi] under `at`,
// over its motion (its corners at the ends and at 64 steps between them), and
// the time step where it is reached (0 start, 64 end).
float farthestCoordinate(const AnimatedTransform& at, const glm::vec3& lo, const glm::vec3& hi, int* step = nullptr);

}  // namespace kdar
