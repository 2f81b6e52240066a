// envmap.h — pbrt-v4's equal-area square ↔ sphere mapping (Clarberg 2008, the
// parameterization of ImageInfiniteLight's maps), in arithmetic and square
// roots only: sin/cos of φ ∈ [0, π/2] from trSinCosQuarter about π/4, and
// pbrt's degree-6 polynomial for atan(b/a)·2/π (trAtanQuarterTurns, tmath.h). Pure math:
// C++ includes it at namespace scope (tracer/shader_kernels.h).
#ifndef KDAR_TRACER_ENVMAP_H
#define KDAR_TRACER_ENVMAP_H
#include "../prelude.h"
#include "tmath.h"

KDAR_FN float trCopySign(float mag, float sgn) { return sgn < 0.0f ? -abs(mag) : abs(mag); }

// [0,1)² → unit sphere, area-preserving (EqualAreaSquareToSphere).
KDAR_FN PRECISE vec3 trEqualAreaSquareToSphere(vec2 p) {
    PRECISE float u = 2.0f * p.x - 1.0f;
    PRECISE float v = 2.0f * p.y - 1.0f;
    PRECISE float up = abs(u);
    PRECISE float vp = abs(v);
    PRECISE float signedDistance = 1.0f - (up + vp);
    PRECISE float d = abs(signedDistance);
    PRECISE float r = 1.0f - d;
    // φ = ((vp − up)/r + 1)·π/4: sin and cos about π/4, rotated by π/4.
    PRECISE float x = 0.0f;
    if (r != 0.0f) x = (vp - up) / r * 0.785398163397448f;
    PRECISE vec2 sc = trSinCosQuarter(x);
    PRECISE float cosPhi = trCopySign((sc.y - sc.x) * 0.707106781186548f, u);
    PRECISE float sinPhi = trCopySign((sc.x + sc.y) * 0.707106781186548f, v);
    PRECISE float z = trCopySign(1.0f - r * r, signedDistance);
    PRECISE float k = r * sqrt(max(2.0f - r * r, 0.0f));
    return vec3(cosPhi * k, sinPhi * k, z);
}

// Unit direction → [0,1]² (EqualAreaSphereToSquare), the inverse of the above.
KDAR_FN PRECISE vec2 trEqualAreaSphereToSquare(vec3 dir) {
    PRECISE float x = abs(dir.x);
    PRECISE float y = abs(dir.y);
    PRECISE float z = abs(dir.z);
    PRECISE float r = sqrt(max(1.0f - z, 0.0f));
    PRECISE float a = max(x, y);
    PRECISE float b = min(x, y);
    if (a == 0.0f) b = 0.0f;
    else b = b / a;
    PRECISE float phi = trAtanQuarterTurns(b);
    if (x < y) phi = 1.0f - phi;
    PRECISE float v = phi * r;
    PRECISE float u = r - v;
    if (dir.z < 0.0f) {  // southern hemisphere: mirror
        PRECISE float t = u;
        u = 1.0f - v;
        v = 1.0f - t;
    }
    u = trCopySign(u, dir.x);
    v = trCopySign(v, dir.y);
    return vec2(0.5f * (u + 1.0f), 0.5f * (v + 1.0f));
}

#endif
