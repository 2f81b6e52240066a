// shading.h — the scene integrand's math: camera ray → first hit → direct
// light, and with Integrator "path" (kdarInfo.path.x > 1) the later bounces.
//
// Materials: Lambert; conductor = GGX (Trowbridge–Reitz) lobe with Smith G and
// the conductor Fresnel of (eta, k) (trFrComplex); coated diffuse = the lobe
// with Schlick Fresnel (F0 = specular colour) plus
// Lambert weighted by (1 - F(cos_i))(1 - F(cos_o)); dielectric = the lobe only.
// Lights: every point / distant light (one shadow ray each), every infinite
// constant light (one cosine-weighted direction from a counter-based hash —
// noise, not an adaptive dimension), and ONE area light picked uniformly by a
// hash of the sample (RNG_LIGHT_PICK) and sampled at (ls, lt) — soft shadows.
// A camera ray that hits an emitter adds its radiance (front side unless
// two-sided); a miss sees the summed infinite lights. Surfaces are shaded
// two-sided (normal flipped toward the viewer). docs/tracers.md has the details.
//
// Path tracing (pbrt-v4's PathIntegrator): at every vertex next-event
// estimation as above, then a BSDF-sampled bounce (cosine for Lambert, GGX
// half vectors for the lobe, an even mixture for coated diffuse) with Russian
// roulette from the second bounce on. Area lights are counted by both
// strategies with the power heuristic; infinite lights only by the bounce
// (which finds them on a miss) when a bounce follows, by next-event
// estimation at the last vertex. The first vertex uses the sample's (ls, lt);
// later vertices draw theirs, the light pick and the bounce from the
// counter-based hash of the sample and the depth (TR_RNG_PATH): the render
// space stays the first hit's.
//
// Needs, supplied by the includer: bool traceClosest(TrRay, INOUT(TrHit)) and
// bool traceOccluded(TrRay) (declared before this file in GLSL, members of the
// same struct in C++), and the buffers kdarCamera, kdarInfo, kdarInstances,
// kdarTriangles, kdarMaterials, kdarLights, kdarAreaLights, kdarLightCdf.
// C++: include rng.h, camera.h and their includes at namespace scope first.
#ifndef KDAR_TRACER_SHADING_H
#define KDAR_TRACER_SHADING_H
#include "../prelude.h"
#include "../rng.h"
#include "scene_abi.h"
#include "tmath.h"
#include "motion.h"
#include "ray.h"
#include "camera.h"
#include "envmap.h"

#define TR_RNG_ENV (RNG_MISC + 0x100u)  // + 2·light, + 2·light + 1: infinite-light directions
#define TR_SHADOW_END 0.9999f            // shadow rays to a point stop at this fraction
#define TR_RNG_PATH (RNG_MISC + 0x100000u)  // + 8·depth + k: bounce k 0-1 direction, 2 lobe, 3 roulette, 4-5 light point

KDAR_FN TrXform trInstanceXformAt(uint i, float time) { return trMotionAt(kdarInstances[i].motion, time); }

// A key for the hash that depends only on the sample's coordinates (and seed).
KDAR_FN uint trSampleKey(TrSample s, uint seed) {
    uvec4 a = pcg4d(uvec4(floatBitsToUint(s.x), floatBitsToUint(s.y), floatBitsToUint(s.t), floatBitsToUint(s.u)));
    uvec4 b = pcg4d(uvec4(floatBitsToUint(s.v), floatBitsToUint(s.ls), floatBitsToUint(s.lt), seed) ^ a);
    return b.x;
}

// Unit geometric normal at world point p of a hit, oriented as pbrt orients it
// (triangle: cross(p1-p0, p2-p0); sphere: outward; flipped by ReverseOrientation).
KDAR_FN vec3 trSurfaceNormal(TrHit hit, vec3 p, float time) {
    TrXform x = trInstanceXformAt(hit.inst, time);
    PRECISE vec3 no;
    if (hit.tri == TR_NONE) no = trXfPoint(x.inv, p);
    else no = trCross(trXyz(kdarTriangles[hit.tri].e1), trXyz(kdarTriangles[hit.tri].e2));
    PRECISE vec3 nw = trXfNormal(x.inv, no);
    if (kdarInstances[hit.inst].shade.z != 0u) nw = -nw;
    return trNormalize(nw);
}

KDAR_FN PRECISE vec3 trSchlick(vec3 f0, float c) {
    PRECISE float m = 1.0f - c;
    PRECISE float m2 = m * m;
    PRECISE float m5 = m2 * m2 * m;
    return f0 + (vec3(1.0f, 1.0f, 1.0f) - f0) * m5;
}

KDAR_FN PRECISE float trSmithG1(float a2, float c) {
    return 2.0f * c / (c + sqrt(a2 + (1.0f - a2) * (c * c)));
}

// GGX (Trowbridge–Reitz) density of half vectors with n·h = nh.
KDAR_FN PRECISE float trGgxD(float a2, float nh) {
    PRECISE float dd = nh * nh * (a2 - 1.0f) + 1.0f;
    return a2 / (TR_PI * dd * dd);
}

// BRDF value f(wo, wi) about the (viewer-facing) normal n; 0 below the horizon.
KDAR_FN vec3 trBrdf(uint m, vec3 n, vec3 wo, vec3 wi) {
    PRECISE float ci = trDot(n, wi);
    PRECISE float co = trDot(n, wo);
    if (!(ci > 1.0e-7f) || !(co > 1.0e-7f)) return vec3(0.0f, 0.0f, 0.0f);
    uint kind = kdarMaterials[m].kind.x;
    PRECISE vec3 diffuse = trXyz(kdarMaterials[m].diffuse) * TR_INV_PI;
    if (kind == TR_MAT_DIFFUSE) return diffuse;
    PRECISE vec3 f0 = trXyz(kdarMaterials[m].specular);
    PRECISE float alpha = kdarMaterials[m].specular.w;
    PRECISE float a2 = alpha * alpha;
    PRECISE vec3 h = trNormalize(wi + wo);
    PRECISE float nh = trDot(n, h);
    PRECISE float hi = max(trDot(h, wi), 0.0f);
    PRECISE float D = trGgxD(a2, nh);
    PRECISE float G = trSmithG1(a2, co) * trSmithG1(a2, ci);
    PRECISE vec3 F;
    if (kind == TR_MAT_CONDUCTOR)
        F = vec3(trFrComplex(hi, kdarMaterials[m].eta.x, kdarMaterials[m].k.x),
                 trFrComplex(hi, kdarMaterials[m].eta.y, kdarMaterials[m].k.y),
                 trFrComplex(hi, kdarMaterials[m].eta.z, kdarMaterials[m].k.z));
    else
        F = trSchlick(f0, hi);
    PRECISE vec3 spec = F * (D * G / (4.0f * co * ci));
    if (kind != TR_MAT_COATED) return spec;
    PRECISE vec3 one = vec3(1.0f, 1.0f, 1.0f);
    return spec + diffuse * ((one - trSchlick(f0, ci)) * (one - trSchlick(f0, co)));
}

// Solid-angle density with which trSampleBsdf picks wi: cos/pi for Lambert,
// D(h)·(n·h) / (4 wo·h) for the lobe, their even mixture for coated diffuse.
KDAR_FN PRECISE float trBsdfPdf(uint m, vec3 n, vec3 wo, vec3 wi) {
    PRECISE float ci = trDot(n, wi);
    PRECISE float co = trDot(n, wo);
    if (!(ci > 1.0e-7f) || !(co > 1.0e-7f)) return 0.0f;
    uint kind = kdarMaterials[m].kind.x;
    PRECISE float diffuse = ci * TR_INV_PI;
    if (kind == TR_MAT_DIFFUSE) return diffuse;
    PRECISE float alpha = kdarMaterials[m].specular.w;
    PRECISE vec3 h = trNormalize(wi + wo);
    PRECISE float oh = trDot(wo, h);
    PRECISE float nh = trDot(n, h);
    PRECISE float lobe = 0.0f;
    if (oh > 0.0f) lobe = trGgxD(alpha * alpha, nh) * nh / (4.0f * oh);
    if (kind == TR_MAT_COATED) return 0.5f * diffuse + 0.5f * lobe;
    return lobe;
}

// A direction wi for the BSDF of material m (viewer-facing normal n), from
// u1, u2 (the direction) and uLobe (coated diffuse: which lobe). Returns false
// when the direction falls below the horizon. The half vector has density
// D(h)·(n·h): cos²θ = (1 − ξ)/(1 + (α² − 1)ξ) with ξ = r² and φ the angle of the
// concentric-disk point (area-preserving: ξ and φ uniform, no trigonometry).
KDAR_FN bool trSampleBsdf(uint m, vec3 n, vec3 wo, float u1, float u2, float uLobe, OUT(vec3) wi) {
    uint kind = kdarMaterials[m].kind.x;
    vec3 t1;
    vec3 t2;
    trTangents(n, t1, t2);
    if (kind == TR_MAT_DIFFUSE || (kind == TR_MAT_COATED && uLobe < 0.5f)) {
        wi = trNormalize(trFromLocal(trCosineHemisphere(u1, u2), t1, t2, n));
    } else {
        PRECISE float alpha = kdarMaterials[m].specular.w;
        PRECISE vec2 d = trConcentricDisk(u1, u2);
        PRECISE float r2 = d.x * d.x + d.y * d.y;
        PRECISE float c2 = (1.0f - r2) / (1.0f + (alpha * alpha - 1.0f) * r2);
        PRECISE float cosT = sqrt(max(c2, 0.0f));
        PRECISE float sinT = sqrt(max(1.0f - c2, 0.0f));
        PRECISE float r = sqrt(r2);
        PRECISE vec3 hl = vec3(0.0f, 0.0f, 1.0f);
        if (r > 0.0f) hl = vec3(sinT * (d.x / r), sinT * (d.y / r), cosT);
        PRECISE vec3 h = trNormalize(trFromLocal(hl, t1, t2, n));
        PRECISE float oh = trDot(wo, h);
        if (!(oh > 0.0f)) return false;
        wi = h * (2.0f * oh) - wo;
    }
    return trDot(n, wi) > 1.0e-7f;
}

// The power heuristic's weight of a strategy of density a against one of b.
KDAR_FN PRECISE float trPowerHeuristic(float a, float b) {
    if (!(a > 0.0f)) return 0.0f;
    PRECISE float q = b / a;
    return 1.0f / (1.0f + q * q);
}

// World area of triangle `tri` under x, and of an instance's sphere (radius r)
// at object-space unit normal n0 (uniform density in object-space area).
KDAR_FN PRECISE float trTriangleWorldArea(TrXform x, uint tri) {
    return 0.5f * trLength(trCross(trXfVector(x.fwd, trXyz(kdarTriangles[tri].e1)),
                                   trXfVector(x.fwd, trXyz(kdarTriangles[tri].e2))));
}
KDAR_FN PRECISE float trSphereWorldArea(TrXform x, float r, vec3 n0) {
    vec3 t1;
    vec3 t2;
    trTangents(n0, t1, t2);
    PRECISE float jac = trLength(trCross(trXfVector(x.fwd, t1), trXfVector(x.fwd, t2)));
    return 4.0f * TR_PI * r * r * jac;
}

// A point on area light j at time `time` from (ls, lt): world point, unit
// emitting-side normal and the area density (per world area) of the choice.
KDAR_FN bool trSampleAreaLight(uint j, float ls, float lt, float time, OUT(vec3) pl, OUT(vec3) nl,
                               OUT(float) pdfA) {
    uint inst = kdarAreaLights[j].info.x;
    uint count = kdarAreaLights[j].info.z;
    TrXform x = trInstanceXformAt(inst, time);
    PRECISE vec3 nw;
    PRECISE float area;
    PRECISE float pick = 1.0f;
    if (count == 0u) {  // sphere: uniform in object-space area, density by the Jacobian
        PRECISE float r = kdarInstances[inst].boundsLo.w;
        PRECISE vec3 n0 = trUniformSphere(ls, lt);
        pl = trXfPoint(x.fwd, n0 * r);
        nw = trXfNormal(x.inv, n0);
        area = trSphereWorldArea(x, r, n0);
    } else {  // triangle by area CDF (ls reused within its bucket), point by the sqrt warp
        uint first = kdarAreaLights[j].info.y;
        uint lo = 0u;
        uint hi = count - 1u;
        while (lo < hi) {
            uint mid = (lo + hi) / 2u;
            if (kdarLightCdf[first + mid] > ls) hi = mid;
            else lo = mid + 1u;
        }
        PRECISE float c0 = lo > 0u ? kdarLightCdf[first + lo - 1u] : 0.0f;
        PRECISE float c1 = kdarLightCdf[first + lo];
        pick = c1 - c0;
        if (!(pick > 0.0f)) return false;
        PRECISE float lsr = min((ls - c0) / pick, 0.99999994f);
        uint tri = kdarInstances[inst].geom.z + lo;
        PRECISE vec3 e1 = trXyz(kdarTriangles[tri].e1);
        PRECISE vec3 e2 = trXyz(kdarTriangles[tri].e2);
        PRECISE float su = sqrt(lsr);
        PRECISE float b1 = su * (1.0f - lt);
        PRECISE float b2 = su * lt;
        PRECISE vec3 po = (trXyz(kdarTriangles[tri].p0) + e1 * b1) + e2 * b2;
        pl = trXfPoint(x.fwd, po);
        nw = trXfNormal(x.inv, trCross(e1, e2));
        area = trTriangleWorldArea(x, tri);
    }
    if (kdarInstances[inst].shade.z != 0u) nw = -nw;
    nl = trNormalize(nw);
    if (!(area > 0.0f)) return false;
    pdfA = pick / area;
    return true;
}

// Image infinite lights (kdarEnvMap, scene_abi.h). A direction's texel: the
// map looked up nearest, as pbrt-v4's ImageInfiniteLight does.
KDAR_FN uint trEnvTexel(uint l, vec3 dir) {
    uint o = kdarLights[l].kind.y;
    uint n = kdarLights[l].kind.z;
    PRECISE float lx = (kdarEnvMap[o + 0u] * dir.x + kdarEnvMap[o + 1u] * dir.y) + kdarEnvMap[o + 2u] * dir.z;
    PRECISE float ly = (kdarEnvMap[o + 3u] * dir.x + kdarEnvMap[o + 4u] * dir.y) + kdarEnvMap[o + 5u] * dir.z;
    PRECISE float lz = (kdarEnvMap[o + 6u] * dir.x + kdarEnvMap[o + 7u] * dir.y) + kdarEnvMap[o + 8u] * dir.z;
    PRECISE vec2 uv = trEqualAreaSphereToSquare(trNormalize(vec3(lx, ly, lz)));
    uint i = min(uint(uv.x * float(n)), n - 1u);
    uint j = min(uint(uv.y * float(n)), n - 1u);
    return j * n + i;
}

// Radiance arriving along -dir... from direction dir (world, any length).
KDAR_FN vec3 trEnvRadiance(uint l, vec3 dir) {
    uint t = kdarLights[l].kind.y + 18u + 3u * trEnvTexel(l, dir);
    return vec3(kdarEnvMap[t], kdarEnvMap[t + 1u], kdarEnvMap[t + 2u]);
}

// Solid-angle density with which trSampleEnv picks direction dir.
KDAR_FN PRECISE float trEnvPdf(uint l, vec3 dir) {
    if (kdarLights[l].kind.w != 0u) return 0.0f;
    uint n = kdarLights[l].kind.z;
    return kdarEnvMap[kdarLights[l].kind.y + 18u + 3u * n * n + trEnvTexel(l, dir)] * (0.25f * TR_INV_PI);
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
        if (kdarEnvMap[first + mid] > u) hi = mid;
        else lo = mid + 1u;
    }
    PRECISE float c0 = lo > 0u ? kdarEnvMap[first + lo - 1u] : 0.0f;
    PRECISE float w = kdarEnvMap[first + lo] - c0;
    frac = 0.0f;
    if (w > 0.0f) frac = min((u - c0) / w, 0.99999994f);
    return lo;
}

// A world direction toward image light l, by its piecewise-constant density
// over the square (row by the marginal, column by the row's conditional).
KDAR_FN bool trSampleEnv(uint l, float u1, float u2, OUT(vec3) dir, OUT(float) pdf) {
    if (kdarLights[l].kind.w != 0u) return false;
    uint o = kdarLights[l].kind.y;
    uint n = kdarLights[l].kind.z;
    uint marginal = o + 18u + 4u * n * n;
    float fy;
    float fx;
    uint j = trEnvSearch(marginal, n, u1, fy);
    uint i = trEnvSearch(marginal + n + j * n, n, u2, fx);
    PRECISE vec2 uv = vec2((float(i) + fx) / float(n), (float(j) + fy) / float(n));
    PRECISE vec3 w = trEqualAreaSquareToSphere(uv);
    PRECISE float wx = (kdarEnvMap[o + 9u] * w.x + kdarEnvMap[o + 10u] * w.y) + kdarEnvMap[o + 11u] * w.z;
    PRECISE float wy = (kdarEnvMap[o + 12u] * w.x + kdarEnvMap[o + 13u] * w.y) + kdarEnvMap[o + 14u] * w.z;
    PRECISE float wz = (kdarEnvMap[o + 15u] * w.x + kdarEnvMap[o + 16u] * w.y) + kdarEnvMap[o + 17u] * w.z;
    dir = trNormalize(vec3(wx, wy, wz));
    pdf = kdarEnvMap[o + 18u + 3u * n * n + j * n + i] * (0.25f * TR_INV_PI);
    return pdf > 0.0f;
}

// What a ray escaping along dir sees: the constant infinite lights, and the
// image lights, each weighted against its own sampling by the power heuristic
// when bsdfPdf > 0 (a BSDF-sampled bounce; 0: a camera ray, weight 1).
KDAR_FN vec3 trEscaped(vec3 dir, float bsdfPdf) {
    PRECISE vec3 sum = trXyz(kdarInfo.env);
    for (uint l = 0u; l < kdarInfo.counts.y; l = l + 1u) {
        if (kdarLights[l].kind.x != TR_LIGHT_IMAGE) continue;
        PRECISE vec3 Le = trEnvRadiance(l, dir);
        if (bsdfPdf > 0.0f) Le = Le * trPowerHeuristic(bsdfPdf, trEnvPdf(l, dir));
        sum = sum + Le;
    }
    return sum;
}

// Area density (per world area) with which trSampleAreaLight picks the point p
// of area light j that a ray hit on triangle `tri` (TR_NONE: the sphere).
KDAR_FN PRECISE float trAreaLightPdfA(uint j, uint tri, vec3 p, float time) {
    uint inst = kdarAreaLights[j].info.x;
    TrXform x = trInstanceXformAt(inst, time);
    PRECISE float pick = 1.0f;
    PRECISE float area;
    if (kdarAreaLights[j].info.z == 0u) {
        area = trSphereWorldArea(x, kdarInstances[inst].boundsLo.w, trNormalize(trXfPoint(x.inv, p)));
    } else {
        uint first = kdarAreaLights[j].info.y;
        uint k = tri - kdarInstances[inst].geom.z;
        PRECISE float c0 = k > 0u ? kdarLightCdf[first + k - 1u] : 0.0f;
        pick = kdarLightCdf[first + k] - c0;
        area = trTriangleWorldArea(x, tri);
    }
    if (!(area > 0.0f)) return 0.0f;
    return pick / area;
}

// The origin of rays leaving surface point p on the side of ns: off the
// surface by 1e-4 of |p|, and of the scene's extent up to 1 (a scene 1e-5
// across keeps its contact shadows).
KDAR_FN PRECISE vec3 trOffsetOrigin(vec3 p, vec3 ns) {
    return p + ns * (1.0e-4f * (kdarInfo.scale.x + trMaxAbs3(p)));
}

// value if the segment po + s·dir, s in (0, tmax), is unoccluded; else 0.
KDAR_FN vec3 trIfVisible(vec3 po, vec3 dir, float tmax, float time, vec3 value) {
    TrRay r;
    r.o = po;
    r.d = dir;
    r.tmin = 0.0f;
    r.tmax = tmax;
    r.time = time;
    if (traceOccluded(r)) return vec3(0.0f, 0.0f, 0.0f);
    return value;
}

// value if the segment from po to TR_SHADOW_END of the way to `target` is
// unoccluded. The shadow ray's direction is a unit vector (t in world units):
// with the unnormalised po→target, a scene 1e10 across squared it twice in
// the ray–sphere and ray–triangle tests and overflowed (no shadows).
KDAR_FN vec3 trIfVisibleTo(vec3 po, vec3 target, float time, vec3 value) {
    PRECISE vec3 v = target - po;
    PRECISE float len = trLength(v);
    if (!(len > 0.0f)) return value;
    return trIfVisible(po, trNormalize(v), TR_SHADOW_END * len, time, value);
}

// Radiance reflected at p (viewer-facing normal ns) from all lights, the
// area light at (ls, lt). depth: the vertex (0 = the first hit) keys the
// hashes. bounces: a BSDF-sampled bounce follows, which finds the infinite
// lights (skipped here) and the area lights (weighted against it by the power
// heuristic). With bounces false it is plain direct lighting.
KDAR_FN vec3 trDirectLight(float ls, float lt, uint key, uint depth, uint m, vec3 p, vec3 ns, vec3 wo, float time,
                           bool bounces) {
    PRECISE vec3 sum = vec3(0.0f, 0.0f, 0.0f);
    PRECISE vec3 po = trOffsetOrigin(p, ns);
    uint seed = kdarInfo.counts.w;
    for (uint l = 0u; l < kdarInfo.counts.y; l = l + 1u) {
        uint kind = kdarLights[l].kind.x;
        PRECISE vec3 L = trXyz(kdarLights[l].radiance);
        PRECISE vec3 lv = trXyz(kdarLights[l].vec);
        if (kind == TR_LIGHT_POINT) {
            PRECISE vec3 wi = lv - p;
            PRECISE float d2 = trDot(wi, wi);
            if (!(d2 > 1.0e-36f)) continue;  // a light on the surface (and no denormal d2)
            PRECISE float dist = sqrt(d2);
            PRECISE vec3 wn = wi / dist;
            PRECISE vec3 f = trBrdf(m, ns, wo, wn);
            if (f.x == 0.0f && f.y == 0.0f && f.z == 0.0f) continue;
            PRECISE vec3 val = f * L * (trDot(ns, wn) / d2);
            sum = sum + trIfVisibleTo(po, lv, time, val);
        } else if (kind == TR_LIGHT_DISTANT) {
            PRECISE vec3 f = trBrdf(m, ns, wo, lv);
            if (f.x == 0.0f && f.y == 0.0f && f.z == 0.0f) continue;
            PRECISE vec3 val = f * L * trDot(ns, lv);
            sum = sum + trIfVisible(po, lv, TR_INF_T, time, val);
        } else if (kind == TR_LIGHT_IMAGE) {
            vec3 wi;
            float pdfL;
            if (!trSampleEnv(l, rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l),
                             rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l + 1u), wi, pdfL))
                continue;
            PRECISE vec3 f = trBrdf(m, ns, wo, wi);
            if (f.x == 0.0f && f.y == 0.0f && f.z == 0.0f) continue;
            PRECISE vec3 val = f * trEnvRadiance(l, wi) * (trDot(ns, wi) / pdfL);
            if (bounces) val = val * trPowerHeuristic(pdfL, trBsdfPdf(m, ns, wo, wi));
            sum = sum + trIfVisible(po, wi, TR_INF_T, time, val);
        } else if (!bounces) {
            vec3 t1;
            vec3 t2;
            trTangents(ns, t1, t2);
            PRECISE vec3 loc = trCosineHemisphere(rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l),
                                                  rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l + 1u));
            PRECISE vec3 wi = trNormalize(trFromLocal(loc, t1, t2, ns));
            PRECISE vec3 f = trBrdf(m, ns, wo, wi);
            if (f.x == 0.0f && f.y == 0.0f && f.z == 0.0f) continue;
            PRECISE vec3 val = f * L * TR_PI;  // L f cos / (cos / pi)
            sum = sum + trIfVisible(po, wi, TR_INF_T, time, val);
        }
    }
    uint nArea = kdarInfo.counts.z;
    if (nArea > 0u) {
        uint j = rngUint(seed, key, depth, RNG_LIGHT_PICK) % nArea;
        vec3 pl;
        vec3 nl;
        float pdfA = 0.0f;
        if (trSampleAreaLight(j, ls, lt, time, pl, nl, pdfA)) {
            PRECISE vec3 wi = pl - p;
            PRECISE float d2 = trDot(wi, wi);
            if (d2 > 1.0e-36f) {
                PRECISE float dist = sqrt(d2);
                PRECISE vec3 wn = wi / dist;
                uint inst = kdarAreaLights[j].info.x;
                PRECISE float cl = -trDot(nl, wn);
                if (kdarInstances[inst].emission.w != 0.0f) cl = abs(cl);
                PRECISE vec3 f = trBrdf(m, ns, wo, wn);
                if (cl > 0.0f && !(f.x == 0.0f && f.y == 0.0f && f.z == 0.0f)) {
                    PRECISE vec3 Le = trXyz(kdarInstances[inst].emission);
                    PRECISE float g = trDot(ns, wn) * cl / (d2 * pdfA) * float(nArea);
                    if (bounces) {  // the light's solid-angle density against the BSDF's
                        PRECISE float pdfL = pdfA / float(nArea) * d2 / cl;
                        g = g * trPowerHeuristic(pdfL, trBsdfPdf(m, ns, wo, wn));
                    }
                    sum = sum + trIfVisibleTo(po, pl, time, Le * f * g);
                }
            }
        }
    }
    return sum;
}

// Raster motion of the surface point p of instance `inst` (hit at `time`) over
// the shutter; exactly zero when neither the instance nor the camera moves.
KDAR_FN vec2 trScreenVelocity(uint inst, vec3 p, float time) {
    if (kdarInstances[inst].motion.times.w == 0.0f && kdarCamera.motion.times.w == 0.0f)
        return vec2(0.0f, 0.0f);
    PRECISE vec3 pObj = trXfPoint(trInstanceXformAt(inst, time).inv, p);
    float t0 = kdarCamera.shutter.y;
    float t1 = kdarCamera.shutter.z;
    vec2 r0;
    vec2 r1;
    if (!trProjectToRaster(kdarCamera, trXfPoint(trInstanceXformAt(inst, t0).fwd, pObj), t0, r0))
        return vec2(0.0f, 0.0f);
    if (!trProjectToRaster(kdarCamera, trXfPoint(trInstanceXformAt(inst, t1).fwd, pObj), t1, r1))
        return vec2(0.0f, 0.0f);
    return r1 - r0;
}

// Light leaves the visible side of an emitter (front unless two-sided).
KDAR_FN bool trEmitsToward(uint inst, float co) {
    return kdarInstances[inst].shade.y != TR_NONE && (co > 0.0f || kdarInstances[inst].emission.w != 0.0f);
}

KDAR_FN TrResult trShadeSample(TrSample s) {
    TrResult res;
    res.rgb = vec3(0.0f, 0.0f, 0.0f);
    res.depth = uintBitsToFloat(0x7F800000u);
    res.velocity = vec2(0.0f, 0.0f);
    float time = trCameraTime(kdarCamera, s.t);
    vec3 dirCam;
    TrRay ray = trCameraRay(kdarCamera, s.x, s.y, s.u, s.v, time, dirCam);
    TrHit hit;
    if (!traceClosest(ray, hit)) {
        res.rgb = trEscaped(ray.d, 0.0f);
        return res;
    }
    res.depth = hit.t * dirCam.z;
    PRECISE vec3 p = ray.o + ray.d * hit.t;
    PRECISE vec3 ng = trSurfaceNormal(hit, p, time);
    PRECISE vec3 wo = -trNormalize(ray.d);
    PRECISE float co = trDot(ng, wo);
    PRECISE vec3 ns = co < 0.0f ? -ng : ng;
    uint inst = hit.inst;
    res.velocity = trScreenVelocity(inst, p, time);
    PRECISE vec3 rgb = vec3(0.0f, 0.0f, 0.0f);
    if (trEmitsToward(inst, co)) rgb = trXyz(kdarInstances[inst].emission);
    uint seed = kdarInfo.counts.w;
    uint key = trSampleKey(s, seed);
    uint maxDepth = kdarInfo.path.x;
    PRECISE vec3 beta = vec3(1.0f, 1.0f, 1.0f);
    float ls = s.ls;
    float lt = s.lt;
    for (uint depth = 0u; depth < maxDepth; depth = depth + 1u) {
        bool bounces = depth + 1u < maxDepth;
        uint m = kdarInstances[inst].shade.x;
        rgb = rgb + beta * trDirectLight(ls, lt, key, depth, m, p, ns, wo, time, bounces);
        if (!bounces) break;
        uint k = TR_RNG_PATH + 8u * depth;
        vec3 wi;
        if (!trSampleBsdf(m, ns, wo, rngFloat(seed, key, 0u, k), rngFloat(seed, key, 0u, k + 1u),
                          rngFloat(seed, key, 0u, k + 2u), wi))
            break;
        PRECISE float pdf = trBsdfPdf(m, ns, wo, wi);
        if (!(pdf > 0.0f)) break;
        beta = beta * trBrdf(m, ns, wo, wi) * (trDot(ns, wi) / pdf);
        // Russian roulette from the second bounce on, as pbrt-v4's PathIntegrator.
        PRECISE float bmax = max(max(beta.x, beta.y), beta.z);
        if (depth >= 1u && bmax < 1.0f) {
            PRECISE float q = 1.0f - bmax;
            if (rngFloat(seed, key, 0u, k + 3u) < q) break;
            beta = beta / (1.0f - q);
        }
        if (!(bmax > 0.0f)) break;
        TrRay next;
        next.o = trOffsetOrigin(p, ns);
        next.d = wi;
        next.tmin = 0.0f;
        next.tmax = TR_INF_T;
        next.time = time;
        if (!traceClosest(next, hit)) {
            rgb = rgb + beta * trEscaped(wi, pdf);
            break;
        }
        p = next.o + wi * hit.t;
        ng = trSurfaceNormal(hit, p, time);
        wo = -wi;
        co = trDot(ng, wo);
        ns = co < 0.0f ? -ng : ng;
        inst = hit.inst;
        if (trEmitsToward(inst, co)) {  // weighted against the light's own sampling
            PRECISE float d2 = hit.t * hit.t;
            PRECISE float pdfA = trAreaLightPdfA(kdarInstances[inst].shade.y, hit.tri, p, time);
            PRECISE float pdfL = pdfA / float(kdarInfo.counts.z) * d2 / abs(co);
            rgb = rgb + beta * trXyz(kdarInstances[inst].emission) * trPowerHeuristic(pdf, pdfL);
        }
        ls = rngFloat(seed, key, 0u, k + 4u);
        lt = rngFloat(seed, key, 0u, k + 5u);
    }
    res.rgb = rgb;
    return res;
}

#endif
