// alpha.h — pbrt-v4's alpha (cut-out) masks: a hit of a shape with an alpha
// texture is ignored, and the ray goes on, where u > a (pbrt's
// GeometricPrimitive::Intersect; IntersectP, for shadow rays, the same), a the
// texture at the hit's (u, v) and u = 1 where a <= 0, else a hash of the ray's
// origin and direction (pbrt's HashFloat(r.o, r.d)): a = 0 removes, a >= 1
// keeps, between them the fraction a of the rays through a point stops there.
// The hash reads only the world ray's bits, so both tracers and both devices
// make the same choice for the same ray and hit.
//
// Needs, supplied by the includer: the buffers kdarInstances, kdarTriangles,
// kdarTexOps and kdarImages. An instance's alpha program is its shade.w
// (TR_ALPHA_FIRST / TR_ALPHA_COUNT, scene_abi.h; 0: none).
#ifndef KDAR_TRACER_ALPHA_H
#define KDAR_TRACER_ALPHA_H
#include "../prelude.h"
#include "../rng.h"
#include "scene_abi.h"
#include "features.h"
#include "ray.h"
#include "texture.h"
#include "shape_uv.h"

// A number in [0, 1) of the ray's 24 bits of origin and direction.
KDAR_FN float trAlphaHash(TrRay ray) {
    uvec4 h = pcg4d(uvec4(floatBitsToUint(ray.o.x), floatBitsToUint(ray.o.y), floatBitsToUint(ray.o.z), RNG_ALPHA));
    h = pcg4d(uvec4(h.x ^ floatBitsToUint(ray.d.x), h.y ^ floatBitsToUint(ray.d.y), h.z ^ floatBitsToUint(ray.d.z), h.w));
    return rngToUnitFloat(h.x);
}

// Instance inst's alpha texture at triangle tri's barycentrics (b1, b2), or
// (tri = TR_NONE) at the quadric's object-space point po; the instance must
// have an alpha program (shade.w != 0).
KDAR_FN float trAlphaAt(uint inst, uint tri, float b1, float b2, vec3 po) {
    uint program = kdarInstances[inst].shade.w;
    vec2 uv;
    if (tri == TR_NONE) {
        uv = trQuadricUvAt(kdarInstances[inst].geom.x, kdarInstances[inst].boundsLo.w,
                           uintBitsToFloat(kdarInstances[inst].geom.z), uintBitsToFloat(kdarInstances[inst].geom.w),
                           kdarInstances[inst].boundsHi.w, po);
    } else {
        uv = trTriangleUvAt(kdarTriangles[tri].uv01, kdarTriangles[tri].uv2, b1, b2);
    }
    // uv-mapped textures only (the host refuses others): no point or normal,
    // and no code of the ops that read them in the traversal (pointOps false).
    return trEvalTexture(TR_ALPHA_FIRST(program), TR_ALPHA_COUNT(program),
                         trTexCtx(uv, vec3(0.0f, 0.0f, 0.0f), vec3(0.0f, 0.0f, 0.0f)), false).x;
}

// Whether instance inst's alpha mask ignores its hit: triangle tri at
// barycentrics (b1, b2), or (tri = TR_NONE) the quadric's object-space point po.
KDAR_FN bool trAlphaIgnores(uint inst, uint tri, float b1, float b2, vec3 po, TrRay worldRay) {
    if (!TR_HAS(TR_F_ALPHA) || kdarInstances[inst].shade.w == 0u) return false;
    float a = trAlphaAt(inst, tri, b1, b2, po);
    if (!(a < 1.0f)) return false;
    float u = a <= 0.0f ? 1.0f : trAlphaHash(worldRay);
    return u > a;
}

// Whether a point that an area light's sampling chose (world point pw; tri,
// b1, b2, po as above) is masked out: pbrt-v4's DiffuseAreaLight::AlphaMasked,
// u > a with u a hash of the point (1 where a <= 0). Next-event estimation
// then finds no light there, as a ray through it finds none (the ray's own
// alpha test): a light of alpha 0 and 1 emits exactly where it is kept.
KDAR_FN bool trAlphaMasksLightPoint(uint inst, uint tri, float b1, float b2, vec3 po, vec3 pw) {
    if (!TR_HAS(TR_F_ALPHA) || kdarInstances[inst].shade.w == 0u) return false;
    float a = trAlphaAt(inst, tri, b1, b2, po);
    if (!(a < 1.0f)) return false;
    if (a <= 0.0f) return true;
    uvec4 h = pcg4d(uvec4(floatBitsToUint(pw.x), floatBitsToUint(pw.y), floatBitsToUint(pw.z), RNG_ALPHA_POINT));
    return rngToUnitFloat(h.x) > a;
}

#endif
