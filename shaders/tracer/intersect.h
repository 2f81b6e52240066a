// intersect.h — ray–primitive tests in object space, exact ops only.
//
// Slab test against an AABB, Möller–Trumbore against a triangle (double-sided),
// ray–sphere (sphere at the origin), ray–cylinder and ray–disk (pbrt-v4's,
// about the z axis) tests with the numerically robust discriminant of Haines et al.
// (Ray Tracing Gems, ch. 7). Hits count when tmin < t < tmax. Pure: include at
// namespace scope in C++.
#ifndef KDAR_TRACER_INTERSECT_H
#define KDAR_TRACER_INTERSECT_H
#include "../prelude.h"
#include "tmath.h"

// invD from trSafeRcp: finite and non-zero, so no 0·inf NaN can arise.
KDAR_FN bool trRayBox(vec3 o, vec3 invD, vec3 lo, vec3 hi, float tmin, float tmax) {
    PRECISE float tx0 = (lo.x - o.x) * invD.x;
    PRECISE float tx1 = (hi.x - o.x) * invD.x;
    PRECISE float ty0 = (lo.y - o.y) * invD.y;
    PRECISE float ty1 = (hi.y - o.y) * invD.y;
    PRECISE float tz0 = (lo.z - o.z) * invD.z;
    PRECISE float tz1 = (hi.z - o.z) * invD.z;
    float tn = max(max(min(tx0, tx1), min(ty0, ty1)), max(min(tz0, tz1), tmin));
    float tf = min(min(max(tx0, tx1), max(ty0, ty1)), min(max(tz0, tz1), tmax));
    return tn <= tf;
}

// Möller–Trumbore. On a hit writes t and the barycentrics (u along e1, v along e2).
KDAR_FN bool trRayTriangle(vec3 o, vec3 d, vec3 p0, vec3 e1, vec3 e2, float tmin, float tmax,
                           OUT(float) tHit, OUT(float) bu, OUT(float) bv) {
    PRECISE vec3 pv = trCross(d, e2);
    PRECISE float det = trDot(e1, pv);
    if (abs(det) < 1.0e-30f) return false;  // parallel (and keeps det out of denormals)
    PRECISE vec3 tv = o - p0;
    PRECISE float u = trDot(tv, pv) / det;
    if (u < 0.0f || u > 1.0f) return false;
    PRECISE vec3 qv = trCross(tv, e1);
    PRECISE float v = trDot(d, qv) / det;
    if (v < 0.0f || u + v > 1.0f) return false;
    PRECISE float t = trDot(e2, qv) / det;
    if (!(t > tmin && t < tmax)) return false;
    tHit = t;
    bu = u;
    bv = v;
    return true;
}

// The roots tn <= tf of a·t² + 2b·t + c = 0 (b: half the usual b) from the
// discriminant disc = r² − |closest approach|² ≥ 0 and tc = −b/a, as Haines et
// al. compute them (no cancellation between b and the root).
KDAR_FN void trRobustRoots(float a, float b, float c, float disc, float tc, OUT(float) tn, OUT(float) tf) {
    PRECISE float h = sqrt(a * disc);
    PRECISE float q = b > 0.0f ? -(b + h) : h - b;
    PRECISE float t0 = tc;
    PRECISE float t1 = tc;
    if (q != 0.0f) {
        t0 = q / a;
        t1 = c / q;
    }
    tn = t0 < t1 ? t0 : t1;
    tf = t0 < t1 ? t1 : t0;
}

// The two roots (tn <= tf) of the ray and the sphere of radius r at the origin.
KDAR_FN bool trSphereRoots(vec3 o, vec3 d, float r, OUT(float) tn, OUT(float) tf) {
    PRECISE float a = trDot(d, d);
    if (!(a > 0.0f)) return false;
    PRECISE float b = trDot(o, d);  // half of the usual b
    PRECISE float tc = -b / a;
    PRECISE vec3 l = o + d * tc;     // closest approach to the centre
    PRECISE float disc = r * r - trDot(l, l);
    if (disc < 0.0f) return false;
    PRECISE float c = trDot(o, o) - r * r;
    trRobustRoots(a, b, c, disc, tc, tn, tf);
    return true;
}

// Sphere of radius r at the origin. Returns the nearest root in (tmin, tmax).
KDAR_FN bool trRaySphere(vec3 o, vec3 d, float r, float tmin, float tmax, OUT(float) tHit) {
    float tn = 0.0f;
    float tf = 0.0f;
    if (!trSphereRoots(o, d, r, tn, tf)) return false;
    if (tn > tmin && tn < tmax) {
        tHit = tn;
        return true;
    }
    if (tf > tmin && tf < tmax) {
        tHit = tf;
        return true;
    }
    return false;
}

// φ = atan2(y, x) of (x, y) in turns, within phimaxTurns (1: the whole turn,
// no test), as pbrt-v4's partial quadrics test it.
KDAR_FN bool trWithinPhimax(float x, float y, float phimaxTurns) {
    if (phimaxTurns >= 1.0f) return true;
    PRECISE float phi = trAngleTurns(x, y);
    if (phi >= 1.0f) phi = 0.0f;
    return phi <= phimaxTurns;
}

// pbrt-v4's partial sphere: z in [zmin, zmax] (each tested only inside ±r, as
// pbrt does) and φ in [0, phimax]; the near root, else the far one, that is
// on it. The whole sphere is trRaySphere itself.
KDAR_FN bool trRayPartialSphere(vec3 o, vec3 d, float r, float zmin, float zmax, float phimaxTurns, float tmin,
                                float tmax, OUT(float) tHit) {
    if (zmin <= -r && zmax >= r && phimaxTurns >= 1.0f) return trRaySphere(o, d, r, tmin, tmax, tHit);
    float tn = 0.0f;
    float tf = 0.0f;
    if (!trSphereRoots(o, d, r, tn, tf)) return false;
    for (int k = 0; k < 2; k = k + 1) {
        PRECISE float t = k == 0 ? tn : tf;
        if (!(t > tmin && t < tmax)) continue;
        PRECISE vec3 p = o + d * t;
        if ((zmin > -r && p.z < zmin) || (zmax < r && p.z > zmax)) continue;
        if (!trWithinPhimax(p.x, p.y, phimaxTurns)) continue;
        tHit = t;
        return true;
    }
    return false;
}

// pbrt-v4's cylinder: radius r about the z axis, z in [zmin, zmax], angle
// φ = atan2(y, x) in [0, phimax] (phimaxTurns in turns; 1: the whole turn, no
// test), open at both ends. The nearest root in (tmin, tmax) inside those
// bounds, as pbrt tries t0 and then t1. The quadratic in x, y is the sphere's
// robust form in two dimensions.
KDAR_FN bool trRayCylinder(vec3 o, vec3 d, float r, float zmin, float zmax, float phimaxTurns, float tmin,
                           float tmax, OUT(float) tHit) {
    PRECISE float a = d.x * d.x + d.y * d.y;
    if (!(a > 0.0f)) return false;  // parallel to the axis
    PRECISE float b = o.x * d.x + o.y * d.y;  // half of the usual b
    PRECISE float tc = -b / a;
    PRECISE float lx = o.x + d.x * tc;  // closest approach to the axis
    PRECISE float ly = o.y + d.y * tc;
    PRECISE float disc = r * r - (lx * lx + ly * ly);
    if (disc < 0.0f) return false;
    PRECISE float c = (o.x * o.x + o.y * o.y) - r * r;
    float tn = 0.0f;
    float tf = 0.0f;
    trRobustRoots(a, b, c, disc, tc, tn, tf);
    for (int k = 0; k < 2; k = k + 1) {
        PRECISE float t = k == 0 ? tn : tf;
        if (!(t > tmin && t < tmax)) continue;
        PRECISE vec3 p = o + d * t;
        if (p.z < zmin || p.z > zmax) continue;
        if (!trWithinPhimax(p.x, p.y, phimaxTurns)) continue;
        tHit = t;
        return true;
    }
    return false;
}

// pbrt-v4's disk: the plane z = height, radius r, an annulus from ri, φ in
// [0, phimax]; both sides hit.
KDAR_FN bool trRayDisk(vec3 o, vec3 d, float r, float height, float ri, float phimaxTurns, float tmin, float tmax,
                       OUT(float) tHit) {
    if (d.z == 0.0f) return false;
    PRECISE float t = (height - o.z) / d.z;
    if (!(t > tmin && t < tmax)) return false;
    PRECISE float px = o.x + d.x * t;
    PRECISE float py = o.y + d.y * t;
    PRECISE float dist2 = px * px + py * py;
    if (dist2 > r * r || dist2 < ri * ri) return false;
    if (!trWithinPhimax(px, py, phimaxTurns)) return false;
    tHit = t;
    return true;
}

#endif
