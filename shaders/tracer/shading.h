// shading.h — the scene integrand's math: camera ray → first hit → direct
// light, and with Integrator "path" (kdarInfo.path.x > 1) the later bounces.
//
// Materials: bsdf.h (diffuse, conductor, coated diffuse, rough and specular
// dielectric, diffuse transmission, mix).
// Lights: every point / distant light (one shadow ray each), every infinite
// constant light (one cosine-weighted direction from a counter-based hash —
// noise, not an adaptive dimension), and ONE area light picked uniformly by a
// hash of the sample (RNG_LIGHT_PICK) and sampled at (ls, lt) — soft shadows.
// A camera ray that hits an emitter adds its radiance (front side unless
// two-sided); a miss sees the summed infinite lights. Surfaces are shaded
// two-sided (normal flipped toward the viewer). docs/tracers.md has the details.
//
// Path tracing (pbrt-v4's PathIntegrator): at every vertex next-event
// estimation as above, then a BSDF-sampled bounce (trSampleBsdf) with Russian
// roulette from the second bounce on; a specular vertex only bounces, and what
// its bounce finds counts with weight 1. Area lights are counted by both
// strategies with the power heuristic; infinite lights only by the bounce
// (which finds them on a miss) when a bounce follows, by next-event
// estimation at the last vertex. The first vertex uses the sample's (ls, lt);
// later vertices draw theirs, the light pick and the bounce from the
// counter-based hash of the sample and the depth (TR_RNG_PATH): the render
// space stays the first hit's.
//
// Geometry at a hit and on area lights (normals, areas, light sampling, uv)
// is surface.h's; image infinite lights (lookup, density, sampling, what an
// escaping ray sees) env_light.h's; the material at a hit (mixes, textured
// parameters, normal and bump maps) hit_material.h's. A narrow lobe's last
// vertex follows its BSDF too (trNarrowLobe); the film's clamp
// (trClampToMaxComponent) ends trShadeSample.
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
#include "features.h"
#include "tmath.h"
#include "motion.h"
#include "ray.h"
#include "camera.h"
#include "envmap.h"
#include "alpha.h"
#include "bsdf.h"
#include "layered.h"
#include "texture.h"
#include "surface.h"
#include "lens.h"
#include "env_light.h"
#include "hit_material.h"

#define TR_RNG_ENV (RNG_MISC + 0x100u)  // + 2·light, + 2·light + 1: infinite-light directions
#define TR_SHADOW_END 0.9999f            // shadow rays to a point stop at this fraction
#define TR_RNG_PATH (RNG_MISC + 0x100000u)  // + 8·depth + k: bounce k 0-1 direction, 2 lobe, 3 roulette, 4-5 light point, 6 mix, 7 channel

// A key for the hash that depends only on the sample's coordinates (and seed).
KDAR_FN uint trSampleKey(TrSample s, uint seed) {
    uvec4 a = pcg4d(uvec4(floatBitsToUint(s.x), floatBitsToUint(s.y), floatBitsToUint(s.t), floatBitsToUint(s.u)));
    uvec4 b = pcg4d(uvec4(floatBitsToUint(s.v), floatBitsToUint(s.ls), floatBitsToUint(s.lt), seed) ^ a);
    return b.x;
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

// The random stream of a layered material's walks at vertex `depth` of the
// sample `key`: slot 0 for its sampling, 1 + l for f toward light l (the
// area light: TR_LAYER_AREA_SLOT). Keyed by the sample, not by the
// directions, so that both tracers draw the same numbers.
#define TR_LAYER_AREA_SLOT 0xFFFFu
KDAR_FN uint trLayerStream(uint key, uint depth, uint slot) { return pcg4d(uvec4(key, depth, TR_RNG_LAYERED, slot)).x; }

// f and the MIS density of any resolved material (layered ones by layered.h).
KDAR_FN vec3 trMaterialF(GpuMaterial m, vec3 n, vec3 wo, vec3 wi, bool front, uint key, uint depth, uint slot) {
    if (trIsLayered(m)) return trLayeredF(m, n, wo, wi, kdarInfo.counts.w, trLayerStream(key, depth, slot));
    return trBsdf(m, n, wo, wi, front);
}
KDAR_FN float trMaterialPdf(GpuMaterial m, vec3 n, vec3 wo, vec3 wi, bool front) {
    if (trIsLayered(m)) return trLayeredPdf(m, n, wo, wi);
    return trBsdfPdf(m, n, wo, wi, front);
}

// Radiance reflected (or transmitted) at p (viewer-facing shading normal ns,
// front: wo on the outward shading normal's side; ng: the viewer-facing
// geometric normal, which places the shadow rays' origins) from all lights, the area light at
// (ls, lt). depth: the vertex (0 = the first hit) keys the hashes. bounces: a
// BSDF-sampled bounce follows, which finds the infinite lights (skipped here)
// and the area lights (weighted against it by the power heuristic). With
// bounces false it is plain direct lighting. Shadow rays leave from the side
// of the light's direction (a transmitting material sees lights behind it).
// pbrt-v4's SpotLight falloff toward v = p − light position: smoothstep(cos θ;
// cos end, cos start), θ in the light's space (scene_abi.h: its rows at kind.y),
// 1 inside the inner cone, 0 outside the outer.
KDAR_FN PRECISE float trSpotFalloff(uint l, vec3 v) {
    uint o = kdarLights[l].kind.y;
    PRECISE vec3 wl = trLightSpace(o, v);
    PRECISE float lx = wl.x;
    PRECISE float ly = wl.y;
    PRECISE float lz = wl.z;
    PRECISE float len = sqrt((lx * lx + ly * ly) + lz * lz);
    if (!(len > 0.0f)) return 0.0f;
    PRECISE float c = ((lx * kdarImages[o + 9u] + ly * kdarImages[o + 10u]) + lz * kdarImages[o + 11u]) / len;
    float cosEnd = kdarImages[o + 12u], cosStart = kdarImages[o + 13u];
    if (c >= cosStart) return 1.0f;
    if (!(c > cosEnd)) return 0.0f;
    PRECISE float t = (c - cosEnd) / (cosStart - cosEnd);
    t = min(t, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// pbrt-v4's GoniometricLight toward v = p − light position: the nearest
// texel of its equal-area image at the light-space direction (scene_abi.h),
// as trEnvTexel finds an environment map's.
KDAR_FN PRECISE float trGoniometricIntensity(uint l, vec3 v) {
    return kdarImages[kdarLights[l].kind.y + 9u + trEnvTexel(l, v)];
}

// pbrt-v4's ProjectionLight toward v: the light-space direction projected
// through a pinhole at tan(fov/2) onto the screen; outside it, or within
// pbrt's hither (z below 1e-3 of the unit direction), nothing; inside, the
// nearest texel (rows top first, the screen's −y at the top).
KDAR_FN PRECISE vec3 trProjectionIntensity(uint l, vec3 v) {
    uint o = kdarLights[l].kind.y;
    PRECISE vec3 wl = trLightSpace(o, v);
    PRECISE float lx = wl.x;
    PRECISE float ly = wl.y;
    PRECISE float lz = wl.z;
    PRECISE float len = sqrt((lx * lx + ly * ly) + lz * lz);
    if (!(lz >= 1.0e-3f * len) || !(len > 0.0f)) return vec3(0.0f, 0.0f, 0.0f);
    PRECISE float sx = kdarImages[o + 9u] * lx / lz;
    PRECISE float sy = kdarImages[o + 9u] * ly / lz;
    float hx = kdarImages[o + 10u];
    float hy = kdarImages[o + 11u];
    if (!(sx >= -hx && sx <= hx && sy >= -hy && sy <= hy)) return vec3(0.0f, 0.0f, 0.0f);
    uint w = kdarLights[l].kind.z;
    uint h = kdarLights[l].kind.w;
    PRECISE float fu = (sx + hx) / (2.0f * hx);
    PRECISE float fv = (sy + hy) / (2.0f * hy);
    uint i = min(uint(fu * float(w)), w - 1u);
    uint j = min(uint(fv * float(h)), h - 1u);
    return trImageVec3(o + 12u + 3u * (j * w + i));
}

KDAR_FN vec3 trDirectLight(float ls, float lt, uint key, uint depth, GpuMaterial m, vec3 p, vec3 ng, vec3 ns, bool front,
                           vec3 wo, float time, bool bounces) {
    PRECISE vec3 sum = vec3(0.0f, 0.0f, 0.0f);
    PRECISE vec3 po = trOffsetOrigin(p, ng);
    PRECISE vec3 poBehind = trOffsetOrigin(p, -ng);
    uint seed = kdarInfo.counts.w;
    uint nLights = kdarInfo.counts.y;
    uint nArea = kdarInfo.counts.z;
    // Slot l < nLights: light l; slot nLights: one sample of the area lights.
    // Each slot gives a direction wi, the radiance L and the scalar factors of
    // L·f·(|cos| or 1)·num/den, the light's density for MIS (0: none), and the
    // shadow ray's end (a point, or none: a direction). The material and the
    // shadow ray are evaluated once below: one copy of each in the kernel.
    uint slots = nArea > 0u ? nLights + 1u : nLights;
    for (uint l = 0u; l < slots; l = l + 1u) {
        vec3 wi = vec3(0.0f, 0.0f, 1.0f);
        PRECISE vec3 L = vec3(0.0f, 0.0f, 0.0f);
        PRECISE float num = 1.0f;
        PRECISE float den = 1.0f;
        PRECISE float pdfMis = 0.0f;
        bool cosine = true;  // false: the direction was drawn by the cosine (it cancels)
        bool toPoint = false;
        vec3 target = p;
        uint slot = 1u + l;
        if (TR_HAS(TR_F_AREA_LIGHTS) && l == nLights) {
            uint j = rngUint(seed, key, depth, RNG_LIGHT_PICK) % nArea;
            vec3 pl;
            vec3 nl;
            float pdfA = 0.0f;
            uint triAt;
            vec2 baryAt;
            vec3 poAt;
            if (!trSampleAreaLight(j, ls, lt, time, pl, nl, pdfA, triAt, baryAt, poAt)) continue;
            // An alpha-masked point emits nothing (pbrt-v4's DiffuseAreaLight::L).
            if (trAlphaMasksLightPoint(kdarAreaLights[j].info.x, triAt, baryAt.x, baryAt.y, poAt, pl)) continue;
            PRECISE vec3 v = pl - p;
            PRECISE float d2 = trDot(v, v);
            if (!(d2 > 1.0e-36f)) continue;  // a light on the surface (and no denormal d2)
            wi = v / sqrt(d2);
            uint inst = kdarAreaLights[j].info.x;
            PRECISE float cl = -trDot(nl, wi);
            if (kdarInstances[inst].emission.w != 0.0f) cl = abs(cl);
            if (!(cl > 0.0f)) continue;
            L = trXyz(kdarInstances[inst].emission);
            num = cl * float(nArea);
            den = d2 * pdfA;
            // the light's solid-angle density against the BSDF's
            if (bounces) pdfMis = pdfA / float(nArea) * d2 / cl;
            toPoint = true;
            target = pl;
            slot = TR_LAYER_AREA_SLOT;
        } else {
            uint kind = kdarLights[l].kind.x;
            L = trXyz(kdarLights[l].radiance);
            PRECISE vec3 lv = trXyz(kdarLights[l].vec);
            bool shaped = TR_HAS(TR_F_SHAPED_LIGHTS) &&
                          (kind == TR_LIGHT_SPOT || kind == TR_LIGHT_GONIOMETRIC || kind == TR_LIGHT_PROJECTION);
            if (kind == TR_LIGHT_POINT || shaped) {
                PRECISE vec3 v = lv - p;
                PRECISE float d2 = trDot(v, v);
                if (!(d2 > 1.0e-36f)) continue;
                if (shaped && kind == TR_LIGHT_SPOT) {
                    PRECISE float falloff = trSpotFalloff(l, -v);
                    if (!(falloff > 0.0f)) continue;
                    L = L * falloff;
                } else if (shaped && kind == TR_LIGHT_GONIOMETRIC) {
                    PRECISE float g = trGoniometricIntensity(l, -v);
                    if (!(g > 0.0f)) continue;
                    L = L * g;
                } else if (shaped && kind == TR_LIGHT_PROJECTION) {
                    PRECISE vec3 c = trProjectionIntensity(l, -v);
                    if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;
                    L = L * c;
                }
                wi = v / sqrt(d2);
                den = d2;
                toPoint = true;
                target = lv;
            } else if (kind == TR_LIGHT_DISTANT) {
                wi = lv;
            } else if (TR_HAS(TR_F_ENV_IMAGE) && kind == TR_LIGHT_IMAGE) {
                float pdfL;
                if (!trSampleEnv(l, p, rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l),
                                 rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l + 1u), wi, pdfL))
                    continue;
                L = trEnvRadiance(l, p, wi);
                den = pdfL;
                if (bounces) pdfMis = pdfL;
            } else if (!bounces) {
                // Cosine-weighted over the hemisphere of ns (L f cos / (cos/π));
                // uniform over the sphere for a material that also transmits
                // (L f |cos| / (1/4π)).
                float u1 = rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l);
                float u2 = rngFloat(seed, key, depth, TR_RNG_ENV + 2u * l + 1u);
                vec3 t1;
                vec3 t2;
                trTangents(ns, t1, t2);
                bool sphere = trTransmits(m);
                PRECISE vec3 loc = sphere ? trUniformSphere(u1, u2) : trCosineHemisphere(u1, u2);
                wi = trNormalize(trFromLocal(loc, t1, t2, ns));
                cosine = sphere;
                num = sphere ? 4.0f * TR_PI : TR_PI;
            } else {
                continue;  // the bounce finds the constant sky
            }
        }
        PRECISE vec3 f = trMaterialF(m, ns, wo, wi, front, key, depth, slot);
        if (f.x == 0.0f && f.y == 0.0f && f.z == 0.0f) continue;
        PRECISE float c = abs(trDot(ns, wi));
        PRECISE float scale = (cosine ? c * num : num) / den;
        if (pdfMis > 0.0f) scale = scale * trPowerHeuristic(pdfMis, trMaterialPdf(m, ns, wo, wi, front));
        PRECISE vec3 val = f * L * scale;
        vec3 origin = trDot(ng, wi) > 0.0f ? po : poBehind;
        vec3 dir = wi;
        float tmax = TR_INF_T;
        // To a point: a unit direction (t in world units: with the unnormalised
        // po→target, a scene 1e10 across squared it twice in the ray–sphere
        // and ray–triangle tests and overflowed) to TR_SHADOW_END of the way.
        if (toPoint) {
            PRECISE vec3 v = target - origin;
            PRECISE float len = trLength(v);
            if (!(len > 0.0f)) {
                sum = sum + val;
                continue;
            }
            dir = trNormalize(v);
            tmax = TR_SHADOW_END * len;
        }
        sum = sum + trIfVisible(origin, dir, tmax, time, val);
    }
    return sum;
}

// Raster motion of the surface point p of instance `inst` (hit at `time`) over
// the shutter; exactly zero when neither the instance nor the camera moves.
KDAR_FN vec2 trScreenVelocity(uint inst, vec3 p, float time) {
    if (!TR_HAS(TR_F_MOTION) || (kdarInstances[inst].motion.times.w == 0.0f && kdarCamera.motion.times.w == 0.0f))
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

// A lobe narrower than alpha 0.05 (a conductor's, a glass's, a coat's or a
// coated conductor's base): next-event estimation alone meets its peak only
// by chance, so at a path's last vertex its own sampled direction is followed
// too, to the emitter or sky it sees, weighted against the lights' sampling
// (MIS), as pbrt's path integrator does at every vertex. Wider lobes keep plain
// next-event estimation there (one ray less; their images as before).
KDAR_FN bool trNarrowLobe(GpuMaterial m) {
    uint k = m.kind.x;
    if (k != TR_MAT_CONDUCTOR && k != TR_MAT_DIELECTRIC && k != TR_MAT_COATED && k != TR_MAT_COATED_CONDUCTOR)
        return false;
    float base = k == TR_MAT_COATED_CONDUCTOR ? m.diffuse.w : 0.0f;
    return (m.specular.w > 0.0f && m.specular.w < 0.05f) || (base > 0.0f && base < 0.05f);
}

// Light leaves the visible side of an emitter (front unless two-sided).
KDAR_FN bool trEmitsToward(uint inst, float co) {
    return kdarInstances[inst].shade.y != TR_NONE && (co > 0.0f || kdarInstances[inst].emission.w != 0.0f);
}

// The sample's value along its camera ray (world space; dirCam the unit
// camera-space direction, whose z gives depth). The screen velocity only when
// `motion` asks for it (0 otherwise): its reprojection over the shutter costs
// what a shadow ray does, and only the kd-tree's error metric reads it.
KDAR_FN TrResult trShadeRay(TrSample s, TrRay ray, vec3 dirCam, float time, bool motion) {
    TrResult res;
    res.rgb = vec3(0.0f, 0.0f, 0.0f);
    res.depth = uintBitsToFloat(0x7F800000u);
    res.velocity = vec2(0.0f, 0.0f);
    TrHit hit;
    if (!traceClosest(ray, hit)) {
        res.rgb = trEscaped(ray.o, ray.d, 0.0f);
        return res;
    }
    res.depth = hit.t * dirCam.z;
    PRECISE vec3 p = ray.o + ray.d * hit.t;
    vec3 ng;
    vec3 nsOut;
    trSurfaceNormals(hit, p, time, ng, nsOut);
    PRECISE vec3 wo = -trNormalize(ray.d);
    // co (geometric) decides the emitting side and the rays' origins; the
    // shading normal the BSDF's side (front) and frame, as pbrt's BSDF.
    PRECISE float co = trDot(ng, wo);
    PRECISE vec3 ngv = co < 0.0f ? -ng : ng;
    bool front = trDot(nsOut, wo) >= 0.0f;
    PRECISE vec3 ns = front ? nsOut : -nsOut;
    uint inst = hit.inst;
    if (motion) res.velocity = trScreenVelocity(inst, p, time);
    PRECISE vec3 rgb = vec3(0.0f, 0.0f, 0.0f);
    if (trEmitsToward(inst, co)) rgb = trXyz(kdarInstances[inst].emission);
    uint seed = kdarInfo.counts.w;
    uint key = trSampleKey(s, seed);
    uint maxDepth = kdarInfo.path.x;
    PRECISE vec3 beta = vec3(1.0f, 1.0f, 1.0f);
    // The η² factors of the refractions so far: roulette judges beta·etaScale,
    // as pbrt-v4 does, so that radiance compressed inside glass is not culled.
    PRECISE float etaScale = 1.0f;
    float ls = s.ls;
    float lt = s.lt;
    uint channel = 3u;  // the one channel a dispersive dielectric left the path (3: all)
    for (uint depth = 0u; depth < maxDepth; depth = depth + 1u) {
        bool bounces = TR_HAS(TR_F_BOUNCES) && depth + 1u < maxDepth;
        uint k = TR_RNG_PATH + 8u * depth;
        uint mi = kdarInstances[inst].shade.x;
        if (TR_HAS(TR_F_MIX) && kdarMaterials[mi].kind.x == TR_MAT_MIX)
            mi = trResolveMaterial(mi, rngFloat(seed, key, 0u, k + 6u), hit, p, ng, time);
        GpuMaterial m = trShadingMaterial(mi, hit, p, ng, time);
        // Dispersion: a dielectric (or a coat) whose index differs between the
        // channels' wavelengths (eta.xyz; a coat's coatEta.xyz) sends each
        // channel its own way. The path keeps one channel, picked uniformly at
        // its first such vertex and carried × 3 (pbrt-v4 terminates its
        // secondary wavelengths there), and refracts by that channel's index
        // at every dielectric and coat after it (a coated conductor's base
        // index is already relative to each channel's coat index).
        bool glassy = m.kind.x == TR_MAT_DIELECTRIC || m.kind.x == TR_MAT_THIN_DIELECTRIC;
        vec3 indices = glassy ? trXyz(m.eta) : trXyz(m.coatEta);
        if (TR_HAS(TR_F_DISPERSION) && (glassy || trIsLayered(m)) &&
            (indices.x != indices.y || indices.y != indices.z)) {
            if (channel == 3u) {
                channel = min(uint(rngFloat(seed, key, 0u, k + 7u) * 3.0f), 2u);
                beta = beta * (channel == 0u ? vec3(3.0f, 0.0f, 0.0f)
                                             : (channel == 1u ? vec3(0.0f, 3.0f, 0.0f) : vec3(0.0f, 0.0f, 3.0f)));
            }
            float index = channel == 0u ? indices.x : (channel == 1u ? indices.y : indices.z);
            if (glassy) m.eta.x = index;
            else m.eta.w = index;
        }
        // A normal map or bump mapping moves the shading normal (and so the
        // BSDF's side and frame); an anisotropic lobe is oriented by the hit's
        // tangent. Both from one evaluation of the surface's derivatives.
        bool bumped = m.tex3.w != 0u || m.tex3.y != 0u;
        if (TR_HAS(TR_F_BUMP_ANISO) && (bumped || trAnisotropic(m))) {
            vec3 dpdu;
            vec3 dpdv;
            vec3 dndu;
            vec3 dndv;
            trSurfaceDerivatives(hit, p, time, ng, nsOut, dpdu, dpdv, dndu, dndv);
            if (bumped) {
                nsOut = trPerturbedNormal(m, hit, p, time, ng, nsOut, dpdu, dpdv, dndu, dndv);
                front = trDot(nsOut, wo) >= 0.0f;
                ns = front ? nsOut : -nsOut;
            }
            if (trAnisotropic(m)) m.aniso = vec4(trShadingTangent(dpdu, ns), m.aniso.w);
        }
        bool specular = trIsSpecular(m);
        // A smooth coat reflects by a delta lobe next to the walks' smooth part.
        bool deltaPart = trIsLayered(m) && m.specular.w == 0.0f;
        // A specular vertex has nothing for next-event estimation to find; at
        // the last vertex it still follows its one direction to what it sees
        // (an emitter, the sky), as pbrt's last bounce adds emission. So does a
        // delta part, whose sampled directions alone are followed there (the
        // rest was next-event estimation's).
        // follow: a direction is sampled from the material (to bounce on, or at
        // the last vertex of a narrow lobe to find emission: trNarrowLobe).
        bool follow = bounces || trNarrowLobe(m);
        if (!specular) rgb = rgb + beta * trDirectLight(ls, lt, key, depth, m, p, ngv, ns, front, wo, time, follow);
        if (!follow && !specular && !deltaPart) break;
        vec3 wi;
        PRECISE float pdf = 0.0f;  // 0: a specular bounce, seen with weight 1
        if (trIsLayered(m)) {  // a walk through the layers: its weight, the MIS density apart
            vec3 weight;
            bool delta;
            if (!trLayeredSample(m, ns, wo, seed, trLayerStream(key, depth, 0u), wi, weight, delta))
                break;
            if (!follow && !delta) break;
            beta = beta * weight;
            if (!delta) {
                pdf = trLayeredPdf(m, ns, wo, wi);
                if (!(pdf > 0.0f)) break;
            }
        } else if (specular) {
            vec3 weight;
            if (!trSampleSpecular(m, ns, wo, front, rngFloat(seed, key, 0u, k + 2u), wi, weight)) break;
            beta = beta * weight;
        } else {
            if (!trSampleBsdf(m, ns, wo, front, rngFloat(seed, key, 0u, k), rngFloat(seed, key, 0u, k + 1u),
                              rngFloat(seed, key, 0u, k + 2u), wi))
                break;
            pdf = trBsdfPdf(m, ns, wo, wi, front);
            if (!(pdf > 0.0f)) break;
            beta = beta * trBsdf(m, ns, wo, wi, front) * (abs(trDot(ns, wi)) / pdf);
        }
        if (m.kind.x == TR_MAT_DIELECTRIC && trDot(ns, wi) < 0.0f) {
            PRECISE float eta = trRelativeEta(m, front);
            etaScale = etaScale * (eta * eta);
        }
        // Russian roulette from the second bounce on, as pbrt-v4's PathIntegrator.
        PRECISE float bmax = max(max(beta.x, beta.y), beta.z);
        PRECISE float rrMax = bmax * etaScale;
        if (depth >= 1u && rrMax < 1.0f) {
            PRECISE float q = 1.0f - rrMax;
            if (rngFloat(seed, key, 0u, k + 3u) < q) break;
            beta = beta / (1.0f - q);
        }
        if (!(bmax > 0.0f)) break;
        TrRay next;
        next.o = trOffsetOrigin(p, trDot(ngv, wi) > 0.0f ? ngv : -ngv);
        next.d = wi;
        next.tmin = 0.0f;
        next.tmax = TR_INF_T;
        next.time = time;
        if (!traceClosest(next, hit)) {
            rgb = rgb + beta * trEscaped(next.o, wi, pdf);
            break;
        }
        p = next.o + wi * hit.t;
        trSurfaceNormals(hit, p, time, ng, nsOut);
        wo = -wi;
        co = trDot(ng, wo);
        ngv = co < 0.0f ? -ng : ng;
        front = trDot(nsOut, wo) >= 0.0f;
        ns = front ? nsOut : -nsOut;
        inst = hit.inst;
        if (trEmitsToward(inst, co)) {  // weighted against the light's own sampling
            PRECISE float w = 1.0f;
            if (pdf > 0.0f) {
                PRECISE float d2 = hit.t * hit.t;
                PRECISE float pdfA = trAreaLightPdfA(kdarInstances[inst].shade.y, hit.tri, p, time);
                PRECISE float pdfL = pdfA / float(kdarInfo.counts.z) * d2 / abs(co);
                w = trPowerHeuristic(pdf, pdfL);
            }
            rgb = rgb + beta * trXyz(kdarInstances[inst].emission) * w;
        }
        if (!bounces) break;
        ls = rngFloat(seed, key, 0u, k + 4u);
        lt = rngFloat(seed, key, 0u, k + 5u);
    }
    res.rgb = rgb;
    return res;
}

// The render-space sample's value: its camera ray shaded, a realistic
// camera's weighted by lens.h (nothing where the lens vignettes it). One call
// of trShadeRay: the shading code is inlined once in the kernels.
// pbrt-v4's RGBFilm::AddSample clamp: a camera sample whose largest sensor
// component exceeds maxcomponentvalue m is scaled by m / that component. The
// default sensor (cie1931) reports CIE XYZ, so the components compared are X, Y
// and Z of the linear sRGB value (the sRGB / D65 matrix, Y(1, 1, 1) = 1, as
// pbrt's normalised emitters); the imaging ratio is already in the emitters.
// A NaN passes unchanged (kdar's sample check reports it).
KDAR_FN vec3 trClampToMaxComponent(vec3 rgb, float m) {
    if (!(m > 0.0f)) return rgb;
    PRECISE float x0 = 0.4124564f * rgb.x;
    PRECISE float x1 = 0.3575761f * rgb.y;
    PRECISE float x2 = 0.1804375f * rgb.z;
    PRECISE float y0 = 0.2126729f * rgb.x;
    PRECISE float y1 = 0.7151522f * rgb.y;
    PRECISE float y2 = 0.0721750f * rgb.z;
    PRECISE float z0 = 0.0193339f * rgb.x;
    PRECISE float z1 = 0.1191920f * rgb.y;
    PRECISE float z2 = 0.9503041f * rgb.z;
    PRECISE float X = x0 + x1 + x2;
    PRECISE float Y = y0 + y1 + y2;
    PRECISE float Z = z0 + z1 + z2;
    float largest = max(X, max(Y, Z));
    if (!(largest > m)) return rgb;
    // rgb / largest first: m / largest alone would fall below the normal
    // floats (and flush to 0) for a sample 1e38 times the clamp.
    PRECISE vec3 unit = rgb / largest;
    return unit * m;
}

KDAR_FN TrResult trShadeSample(TrSample s, bool motion) {
    float time = trCameraTime(kdarCamera, s.t);
    vec3 dirCam;
    TrRay ray;
    float weight = 1.0f;
    bool realistic = TR_HAS(TR_F_REALISTIC) && kdarCamera.shutter.w == TR_CAMERA_REALISTIC;
    if (realistic) {
        vec3 oc;
        trRealisticCameraRay(s.x, s.y, s.u, s.v, oc, dirCam, weight);
        ray = trCameraToWorld(kdarCamera, oc, dirCam, time);
    } else {
        ray = trCameraRay(kdarCamera, s.x, s.y, s.u, s.v, time, dirCam);
    }
    if (!(weight > 0.0f)) {
        TrResult none;
        none.rgb = vec3(0.0f, 0.0f, 0.0f);
        none.depth = uintBitsToFloat(0x7F800000u);
        none.velocity = vec2(0.0f, 0.0f);
        return none;
    }
    TrResult r = trShadeRay(s, ray, dirCam, time, motion);
    if (realistic) r.rgb = r.rgb * weight;
    r.rgb = trClampToMaxComponent(r.rgb, kdarInfo.scale.y);
    return r;
}

#endif
