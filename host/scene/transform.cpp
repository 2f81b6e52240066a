// transform.cpp — decomposition (pbrt-v4's polar decomposition), the nlerp motion
// rule, and pbrt's directive matrices. See scene.h and transform.h.
#include "scene/transform.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/quaternion.hpp>

namespace kdar {

DecomposedTransform decompose(const glm::mat4& m) {
    DecomposedTransform d;
    d.translation = glm::vec3(m[3]);  // column 3 = pbrt's m[0..2][3]
    glm::mat3 M(m);                   // upper 3×3, translation and projective row dropped

    // Polar decomposition M = R S by pbrt-v4's iteration R ← (R + R^-T) / 2, stopping
    // when the largest row sum of |R - Rnext| drops to 1e-4 or after 100 rounds.
    glm::mat3 R = M;
    for (int count = 0; count < 100; ++count) {
        glm::mat3 Rit = glm::transpose(glm::inverse(R));
        glm::mat3 Rnext = (R + Rit) * 0.5f;
        float norm = 0.0f;
        for (int row = 0; row < 3; ++row) {
            float n = std::fabs(R[0][row] - Rnext[0][row]) + std::fabs(R[1][row] - Rnext[1][row]) +
                      std::fabs(R[2][row] - Rnext[2][row]);
            norm = std::max(norm, n);
        }
        R = Rnext;
        if (norm <= 0.0001f) break;
    }
    // A mirroring matrix (det < 0, e.g. pbrt's "Scale -1 1 1") has an orthogonal
    // factor that is not a rotation; kdar moves the reflection into S so that R
    // stays a proper rotation (pbrt leaves this case undefined).
    if (glm::determinant(R) < 0.0f) R = -R;
    d.rotation = glm::normalize(glm::quat_cast(R));
    glm::mat3 S = glm::inverse(R) * M;
    d.scale = glm::mat4(S);
    return d;
}

glm::mat4 compose(const DecomposedTransform& d) {
    glm::mat4 r(glm::mat3_cast(d.rotation));
    glm::mat4 t(1.0f);
    t[3] = glm::vec4(d.translation, 1.0f);
    return t * r * d.scale;
}

DecomposedTransform lerpDecomposed(const DecomposedTransform& a, const DecomposedTransform& b, float t) {
    DecomposedTransform out;
    float s = 1.0f - t;
    out.translation = a.translation * s + b.translation * t;
    glm::quat q1 = b.rotation;
    float dot = (a.rotation.w * q1.w + a.rotation.x * q1.x) + (a.rotation.y * q1.y + a.rotation.z * q1.z);
    if (dot < 0.0f) q1 = -q1;
    glm::quat q(a.rotation.w * s + q1.w * t, a.rotation.x * s + q1.x * t, a.rotation.y * s + q1.y * t,
                a.rotation.z * s + q1.z * t);
    float len = std::sqrt((q.w * q.w + q.x * q.x) + (q.y * q.y + q.z * q.z));
    out.rotation = len > 0.0f ? glm::quat(q.w / len, q.x / len, q.y / len, q.z / len) : a.rotation;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out.scale[c][r] = a.scale[c][r] * s + b.scale[c][r] * t;
    return out;
}

glm::mat4 interpolate(const AnimatedTransform& at, float time) {
    if (!at.animated() || time <= at.startTime) return at.start;
    if (time >= at.endTime) return at.end;
    float t = (time - at.startTime) / (at.endTime - at.startTime);
    return compose(lerpDecomposed(decompose(at.start), decompose(at.end), t));
}

glm::mat4 pbrtTranslate(const glm::vec3& d) {
    glm::mat4 m(1.0f);
    m[3] = glm::vec4(d, 1.0f);
    return m;
}

glm::mat4 pbrtScale(const glm::vec3& s) {
    glm::mat4 m(1.0f);
    m[0][0] = s.x;
    m[1][1] = s.y;
    m[2][2] = s.z;
    return m;
}

glm::mat4 pbrtRotate(float degrees, const glm::vec3& axis) {
    // Normalised in double: in float the squared length of (0, 1, 1e20)
    // overflows and that of (1e-30, 0, 0) underflows, giving a zero or NaN axis.
    glm::dvec3 ad(axis);
    glm::vec3 a(ad / std::sqrt(glm::dot(ad, ad)));
    double theta = double(degrees) * 3.14159265358979323846 / 180.0;
    float sinT = float(std::sin(theta)), cosT = float(std::cos(theta));
    // Rodrigues' formula, row r / column c as pbrt writes it (m[c][r] in glm).
    float R[3][3];
    R[0][0] = a.x * a.x + (1 - a.x * a.x) * cosT;
    R[0][1] = a.x * a.y * (1 - cosT) - a.z * sinT;
    R[0][2] = a.x * a.z * (1 - cosT) + a.y * sinT;
    R[1][0] = a.x * a.y * (1 - cosT) + a.z * sinT;
    R[1][1] = a.y * a.y + (1 - a.y * a.y) * cosT;
    R[1][2] = a.y * a.z * (1 - cosT) - a.x * sinT;
    R[2][0] = a.x * a.z * (1 - cosT) - a.y * sinT;
    R[2][1] = a.y * a.z * (1 - cosT) + a.x * sinT;
    R[2][2] = a.z * a.z + (1 - a.z * a.z) * cosT;
    glm::mat4 m(1.0f);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[c][r] = R[r][c];
    return m;
}

bool pbrtLookAt(const glm::vec3& eye, const glm::vec3& look, const glm::vec3& up, glm::mat4& m) {
    // In double: |look - eye|^2 overflows float for an eye 2e19 away (and is
    // denormal 1e-20 away), which made the view direction 0 and LookAt refused
    // as if eye == look.
    const glm::dvec3 d = glm::dvec3(look) - glm::dvec3(eye);
    const double dl = std::sqrt(glm::dot(d, d));
    const double ul = std::sqrt(glm::dot(glm::dvec3(up), glm::dvec3(up)));
    if (!(dl > 0.0) || !(ul > 0.0)) return false;
    const glm::dvec3 dir = d / dl;
    glm::dvec3 right = glm::cross(glm::dvec3(up) / ul, dir);
    const double rl = std::sqrt(glm::dot(right, right));
    if (!(rl > 1e-6)) return false;
    right /= rl;
    const glm::dvec3 newUp = glm::cross(dir, right);
    // worldFromCamera has columns right, newUp, dir, eye; LookAt returns its inverse.
    glm::mat4 worldFromCamera(glm::vec4(glm::vec3(right), 0.0f), glm::vec4(glm::vec3(newUp), 0.0f),
                              glm::vec4(glm::vec3(dir), 0.0f), glm::vec4(eye, 1.0f));
    m = glm::inverse(worldFromCamera);
    return true;
}

namespace {

// Determinant of the linear part in double (exact for float entries up to
// rounding of the three products), and whether the float inverse is finite.
double linearDeterminant(const glm::mat4& m) {
    glm::dmat3 a = glm::dmat3(glm::mat3(m));
    return glm::determinant(a);
}

bool floatInverseFinite(const glm::mat4& m) {
    glm::mat3 inv = glm::inverse(glm::mat3(m));
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (!std::isfinite(inv[c][r])) return false;
    return true;
}

}  // namespace

std::string whyNotPlaceable(const AnimatedTransform& at) {
    const char* singular = "the current transform is singular (it flattens the shape onto a plane, line or point; "
                           "a Scale with a 0 factor does this) or its inverse overflows single precision";
    bool moving = at.start != at.end;

    constexpr int kSteps = 64;
    DecomposedTransform a, b;
    if (moving) a = decompose(at.start), b = decompose(at.end);
    double firstSign = 0.0;
    for (int k = 0; k <= (moving ? kSteps : 0); ++k) {
        glm::mat4 m = k == 0 ? at.start : k == kSteps ? at.end : compose(lerpDecomposed(a, b, float(k) / kSteps));
        double det = linearDeterminant(m);
        const char* when = !moving ? "" : k == 0 ? " at the start time" : k == kSteps ? " at the end time" : " during the motion";
        if (std::fabs(det) > 3.4028234663852886e38) {
            char num[32];
            std::snprintf(num, sizeof num, "%g", det);
            return std::string("the current transform's determinant ") + num + when +
                   " overflows single precision, so tracers cannot invert it (a Scale beyond about 7e12: give the "
                   "geometry in larger numbers and a smaller Scale)";
        }
        if (det == 0.0 || !floatInverseFinite(m))
            return k == 0 || k == kSteps ? std::string(singular) + when
                                         : "the motion passes through a singular transform between the start and end "
                                           "times (a scale factor crosses 0)";
        double sign = det > 0.0 ? 1.0 : -1.0;
        if (k == 0) firstSign = sign;
        else if (sign != firstSign)
            return "the motion passes through a singular transform between the start and end times (the start and end "
                   "transforms differ in handedness, so a scale factor crosses 0)";
    }
    return "";
}

float farthestCoordinate(const AnimatedTransform& at, const glm::vec3& lo, const glm::vec3& hi, int* step) {
    constexpr int kSteps = 64;
    const bool moving = at.start != at.end;
    DecomposedTransform a, b;
    if (moving) a = decompose(at.start), b = decompose(at.end);
    float far = 0.0f;
    if (step) *step = 0;
    for (int k = 0; k <= (moving ? kSteps : 0); ++k) {
        const glm::mat4 m = k == 0 ? at.start : k == kSteps ? at.end : compose(lerpDecomposed(a, b, float(k) / kSteps));
        for (int c = 0; c < 8; ++c) {
            const glm::vec4 corner((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z, 1.0f);
            const glm::dvec3 w = glm::dmat4(m) * glm::dvec4(corner);  // double: no overflow on the way
            const double f = std::max({std::fabs(w.x), std::fabs(w.y), std::fabs(w.z)});
            if (f > far) {
                far = f > 3.4e38 ? INFINITY : float(f);
                if (step) *step = k;
            }
        }
    }
    return far;
}

}  // namespace kdar
