// env_light.h — image infinite lights (LightSource "infinite" "string
// filename", pbrt-v4's ImageInfiniteLight, with an optional portal): a
// direction's texel, radiance and density in the equal-area map, sampling by
// the map's tabulated distribution, and what a ray escaping the scene sees.
// Part of shading.h (included by it); the map layout is scene_abi.h's.
//
// Needs, supplied by the includer: the buffers kdarInfo, kdarLights and
// kdarImages.
#ifndef KDAR_TRACER_ENV_LIGHT_H
#define KDAR_TRACER_ENV_LIGHT_H
#include "../prelude.h"
#include "scene_abi.h"
#include "features.h"
#include "tmath.h"
#include "envmap.h"
#include "surface.h"

// A world vector in a light's own space: the 3 × 3 rows at kdarImages[o]
// (scene_abi.h: image, spot, goniometric and projection lights).
KDAR_FN PRECISE vec3 trLightSpace(uint o, vec3 v) {
    PRECISE float x = (kdarImages[o + 0u] * v.x + kdarImages[o + 1u] * v.y) + kdarImages[o + 2u] * v.z;
    PRECISE float y = (kdarImages[o + 3u] * v.x + kdarImages[o + 4u] * v.y) + kdarImages[o + 5u] * v.z;
    PRECISE float z = (kdarImages[o + 6u] * v.x + kdarImages[o + 7u] * v.y) + kdarImages[o + 8u] * v.z;
    return vec3(x, y, z);
}

// Image infinite lights (kdarImages, scene_abi.h). A direction's texel: the
// map looked up nearest, as pbrt-v4's ImageInfiniteLight does.
KDAR_FN uint trEnvTexel(uint l, vec3 dir) {
    uint o = kdarLights[l].kind.y;
    uint n = kdarLights[l].kind.z;
    PRECISE vec2 uv = trEqualAreaSphereToSquare(trNormalize(trLightSpace(o, dir)));
    uint i = min(uint(uv.x * float(n)), n - 1u);
    uint j = min(uint(uv.y * float(n)), n - 1u);
    return j * n + i;
}

// A portal's 16 floats (scene_abi.h), after its light's sampling tables:
// corner at +0, edges e1 +3, e2 +6, their duals f1 +9, f2 +12, area +15.
KDAR_FN uint trPortalAt(uint l) {
    uint n = kdarLights[l].kind.z;
    return kdarLights[l].kind.y + 18u + 5u * n * n + n;
}

KDAR_FN vec3 trPortalVec(uint a) { return vec3(kdarImages[a], kdarImages[a + 1u], kdarImages[a + 2u]); }

// pbrt-v4's PortalImageInfiniteLight lets light in only along the rays through
// its portal from the side the portal faces: where the ray origin + t·dir
// (dir toward the light, any length: t is in its units) crosses the
// parallelogram, t ≥ 0, coming from the side its normal faces (dir · n > 0);
// −1 when it does not.
KDAR_FN PRECISE float trPortalHit(uint l, vec3 origin, vec3 dir) {
    PRECISE vec3 n = trXyz(kdarLights[l].vec);
    PRECISE float dn = trDot(dir, n);
    if (!(dn > 0.0f)) return -1.0f;
    uint a = trPortalAt(l);
    PRECISE vec3 c = trPortalVec(a);
    PRECISE float t = trDot(c - origin, n) / dn;
    if (!(t >= 0.0f)) return -1.0f;
    PRECISE vec3 d = (origin + dir * t) - c;
    PRECISE float s = trDot(d, trPortalVec(a + 9u));
    PRECISE float u = trDot(d, trPortalVec(a + 12u));
    if (!(s >= 0.0f && s <= 1.0f && u >= 0.0f && u <= 1.0f)) return -1.0f;
    return t;
}

// Radiance arriving at origin from direction dir (any length: a camera ray's
// under a scaled camera transform).
KDAR_FN vec3 trEnvRadiance(uint l, vec3 origin, vec3 dir) {
    if (kdarLights[l].vec.w != 0.0f && !(trPortalHit(l, origin, dir) >= 0.0f)) return vec3(0.0f, 0.0f, 0.0f);
    return trImageVec3(kdarLights[l].kind.y + 18u + 3u * trEnvTexel(l, dir));
}

// Solid-angle density with which trSampleEnv picks the unit direction dir at origin.
KDAR_FN PRECISE float trEnvPdf(uint l, vec3 origin, vec3 dir) {
    if (kdarLights[l].kind.w != 0u) return 0.0f;
    if (kdarLights[l].vec.w != 0.0f) {
        // By the portal's area: t² / (A cos θ) where the ray crosses it.
        PRECISE float t = trPortalHit(l, origin, dir);
        if (!(t >= 0.0f)) return 0.0f;
        PRECISE float dn = trDot(dir, trXyz(kdarLights[l].vec));
        return (t * t) / (kdarImages[trPortalAt(l) + 15u] * dn);
    }
    uint n = kdarLights[l].kind.z;
    return kdarImages[kdarLights[l].kind.y + 18u + 3u * n * n + trEnvTexel(l, dir)] * (0.25f * TR_INV_PI);
}

// The first entry of cdf[first, first + count) above u (a zero-width bucket is
// never chosen), and u's place inside it in [0, 1). The search trSampleAreaLight
// runs over kdarLightCdf: GLSL cannot hand a buffer to a function, so each
// buffer has its own copy.
KDAR_FN uint trEnvSearch(uint first, uint count, float u, OUT(float) frac) {
    uint lo = 0u;
    uint hi = count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (kdarImages[first + mid] > u) hi = mid;
        else lo = mid + 1u;
    }
    PRECISE float c0 = lo > 0u ? kdarImages[first + lo - 1u] : 0.0f;
    PRECISE float w = kdarImages[first + lo] - c0;
    frac = 0.0f;
    if (w > 0.0f) frac = min((u - c0) / w, 0.99999994f);
    return lo;
}

// A world direction toward image light l from origin: through a portal, a
// uniform point of its parallelogram (solid-angle density d² / (A cos θ)); else
// by the map's piecewise-constant density over the square (row by the
// marginal, column by the row's conditional).
KDAR_FN bool trSampleEnv(uint l, vec3 origin, float u1, float u2, OUT(vec3) dir, OUT(float) pdf) {
    if (kdarLights[l].kind.w != 0u) return false;
    if (kdarLights[l].vec.w != 0.0f) {
        uint a = trPortalAt(l);
        PRECISE vec3 q = (trPortalVec(a) + trPortalVec(a + 3u) * u1) + trPortalVec(a + 6u) * u2;
        PRECISE vec3 v = q - origin;
        PRECISE float d2 = trDot(v, v);
        if (!(d2 > 1.0e-36f)) return false;  // on the portal (and no denormal d2)
        dir = v / sqrt(d2);
        PRECISE float dn = trDot(dir, trXyz(kdarLights[l].vec));
        if (!(dn > 0.0f)) return false;  // the portal faces away: no light through it reaches origin
        pdf = d2 / (kdarImages[a + 15u] * dn);
        return pdf > 0.0f && pdf < TR_INF_T;
    }
    uint o = kdarLights[l].kind.y;
    uint n = kdarLights[l].kind.z;
    uint marginal = o + 18u + 4u * n * n;
    float fy;
    float fx;
    uint j = trEnvSearch(marginal, n, u1, fy);
    uint i = trEnvSearch(marginal + n + j * n, n, u2, fx);
    PRECISE vec2 uv = vec2((float(i) + fx) / float(n), (float(j) + fy) / float(n));
    PRECISE vec3 w = trEqualAreaSquareToSphere(uv);
    PRECISE float wx = (kdarImages[o + 9u] * w.x + kdarImages[o + 10u] * w.y) + kdarImages[o + 11u] * w.z;
    PRECISE float wy = (kdarImages[o + 12u] * w.x + kdarImages[o + 13u] * w.y) + kdarImages[o + 14u] * w.z;
    PRECISE float wz = (kdarImages[o + 15u] * w.x + kdarImages[o + 16u] * w.y) + kdarImages[o + 17u] * w.z;
    dir = trNormalize(vec3(wx, wy, wz));
    pdf = kdarImages[o + 18u + 3u * n * n + j * n + i] * (0.25f * TR_INV_PI);
    return pdf > 0.0f;
}

// What a ray from origin escaping along the unit dir sees: the constant
// infinite lights, and the image lights, each weighted against its own
// sampling by the power heuristic when bsdfPdf > 0 (a BSDF-sampled bounce; 0:
// a camera ray, weight 1).
KDAR_FN vec3 trEscaped(vec3 origin, vec3 dir, float bsdfPdf) {
    PRECISE vec3 sum = trXyz(kdarInfo.env);
    if (!TR_HAS(TR_F_ENV_IMAGE)) return sum;
    for (uint l = 0u; l < kdarInfo.counts.y; l = l + 1u) {
        if (kdarLights[l].kind.x != TR_LIGHT_IMAGE) continue;
        PRECISE vec3 Le = trEnvRadiance(l, origin, dir);
        if (bsdfPdf > 0.0f) Le = Le * trPowerHeuristic(bsdfPdf, trEnvPdf(l, origin, dir));
        sum = sum + Le;
    }
    return sum;
}

#endif
