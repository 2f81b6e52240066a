// shape_uv.h — pbrt-v4's (u, v) of a point on a shape, pure (the shape's
// values are passed in, no buffer is read): surface.h's texture coordinates
// and alpha.h's cut-out test both use it.
#ifndef KDAR_TRACER_SHAPE_UV_H
#define KDAR_TRACER_SHAPE_UV_H
#include "../prelude.h"
#include "scene_abi.h"
#include "tmath.h"

// A sphere of radius r not cut by zmin (a), zmax (b) or phimax.
KDAR_FN bool trIsWholeSphereAt(float r, float a, float b, float phiMaxTurns) {
    return a <= -r && b >= r && phiMaxTurns >= 1.0f;
}

// pbrt-v4's (u, v) of the sphere, cylinder or disk (kind TR_SHAPE_*, radius r,
// a, b its zmin, zmax or height, innerradius, phimax in turns) at the
// object-space point po on it.
KDAR_FN vec2 trQuadricUvAt(uint kind, float r, float a, float b, float phiMaxTurns, vec3 po) {
    if (kind == TR_SHAPE_SPHERE && trIsWholeSphereAt(r, a, b, phiMaxTurns)) return trSphereUv(po);
    PRECISE float phi = trAngleTurns(po.x, po.y);
    if (phi >= 1.0f) phi = 0.0f;
    PRECISE float u = phi / phiMaxTurns;
    if (kind == TR_SHAPE_SPHERE) {  // pbrt's (φ/phimax, (θ − θ(zmin))/(θ(zmax) − θ(zmin))), θ in turns
        PRECISE float theta = trAngleTurns(po.z, sqrt(po.x * po.x + po.y * po.y));
        PRECISE float t0 = trAngleTurns(a, sqrt(max(r * r - a * a, 0.0f)));
        PRECISE float t1 = trAngleTurns(b, sqrt(max(r * r - b * b, 0.0f)));
        return vec2(u, (theta - t0) / (t1 - t0));
    }
    if (kind == TR_SHAPE_CYLINDER) return vec2(u, (po.z - a) / (b - a));  // pbrt's (φ/phimax, (z − zmin)/(zmax − zmin))
    // the disk's: (φ/phimax, (radius − r)/(radius − innerradius))
    PRECISE float rho = sqrt(po.x * po.x + po.y * po.y);
    return vec2(u, (r - rho) / (r - b));
}

// A triangle's (u, v) at barycentrics (b1, b2): its vertices' (uv01.xy,
// uv01.zw, uv2.xy) interpolated.
KDAR_FN vec2 trTriangleUvAt(vec4 uv01, vec4 uv2, float b1, float b2) {
    PRECISE float b0 = 1.0f - b1 - b2;
    PRECISE float u = (uv01.x * b0 + uv01.z * b1) + uv2.x * b2;
    PRECISE float v = (uv01.y * b0 + uv01.w * b1) + uv2.y * b2;
    return vec2(u, v);
}

#endif
