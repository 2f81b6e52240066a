// layered.h — pbrt-v4's LayeredBxDF: coateddiffuse (a dielectric coat over a
// Lambertian base) and coatedconductor (over a conductor), by pbrt's own
// stochastic estimators, two-sided, with pbrt's medium between the layers
// (albedo, Henyey–Greenstein g; σt = 1) where the material has one.
//
// Paper/book: pbrt-v4 §14.3 (Pharr, Jakob, Humphreys), LayeredBxDF::f,
// ::Sample_f. Light enters through the coat (z = thickness, the outside
// above it), bounces between the coat's underside and the base (z = 0),
// attenuated by Tr = exp(−thickness/|cos|) per crossing, and leaves through
// the coat; the base never transmits, so nothing passes the slab.
//   f(wo, wi)     the coat's own reflection plus nsamples random walks of at
//                 most maxdepth bounces from wo, each adding next-event terms
//                 toward wi at the base (through a direction wi refracts to,
//                 importance transport: no 1/η²) and at the coat (the
//                 walk's direction leaving toward wi), weighted against each
//                 other by the power heuristic — pbrt's estimator, with MIS
//                 weights from the densities kdar's interface samplers have
//                 (they sample the whole interface and reject the lobe they
//                 do not want: the same expectation as pbrt's restricted
//                 sampling)
//   sample        a walk from wo through the layers until it leaves through
//                 the coat; its weight is f·|cos|/pdf of the whole path;
//                 delta when every interface on it was smooth
//   pdf           a deterministic stand-in for the multiple-importance
//                 weights of the path integrator (pbrt estimates its own by
//                 more random walks; any density that both strategies use
//                 keeps the estimate unbiased, only the variance changes)
// Russian roulette inside the walks as pbrt (after 3 bounces, below 0.25).
//
// Material encoding (GpuMaterial, gpu_scene.cpp): eta.w the coat's index,
// specular.w its alpha (0: smooth), k.w the thickness, kind.z maxdepth,
// kind.w nsamples; the base: diffuse.rgb (coated diffuse) or eta/k relative
// to the coat and alpha diffuse.w (coated conductor, 0: smooth).
//
// Random numbers: a stream of the counter-based hash, keyed by the caller
// (the sample, the vertex, the light: shading.h), so that both devices and
// both tracers draw the same numbers. Pure functions of their arguments.
#ifndef KDAR_TRACER_LAYERED_H
#define KDAR_TRACER_LAYERED_H
#include "../prelude.h"
#include "../rng.h"
#include "scene_abi.h"
#include "features.h"
#include "tmath.h"
#include "bsdf.h"

#define TR_RNG_LAYERED (RNG_MISC + 0x200u)

KDAR_FN bool trIsLayered(GpuMaterial mat) {
    return TR_HAS(TR_F_LAYERED) && (mat.kind.x == TR_MAT_COATED || mat.kind.x == TR_MAT_COATED_CONDUCTOR);
}

// pbrt's FastExp (2^(x·log2 e) by a cubic for the fraction and the exponent
// bits), written without FMA; 0 below e^−87 (no denormal results) and for NaN.
KDAR_FN PRECISE float trFastExp(float x) {
    if (!(x > -87.0f)) return 0.0f;
    PRECISE float xp = x * 1.442695f;
    PRECISE float fxp = floor(xp);
    PRECISE float f = xp - fxp;
    int i = int(fxp);
    PRECISE float twoToF = 1.0f + f * (0.695556856f + f * (0.226173572f + f * 0.0781455737f));
    int exponent = int((floatBitsToUint(twoToF) >> 23u) & 0xFFu) - 127 + i;
    if (exponent < -126) return 0.0f;
    uint bits = (floatBitsToUint(twoToF) & 0x807FFFFFu) | (uint(exponent + 127) << 23u);
    return uintBitsToFloat(bits);
}

// Transmittance of one crossing of the layer along w (pbrt's Tr).
KDAR_FN PRECISE float trLayerTr(float thickness, vec3 w) {
    if (!(thickness > 1.17549435e-38f)) return 1.0f;
    return trFastExp(-thickness / abs(w.z));
}

// The two interfaces as plain materials of bsdf.h.
KDAR_FN GpuMaterial trCoatInterface(GpuMaterial mat) {
    GpuMaterial t = mat;
    t.kind = uvec4(TR_MAT_DIELECTRIC, mat.specular.w == 0.0f ? 1u : 0u, 0u, 0u);
    t.eta = vec4(mat.eta.w, 0.0f, 0.0f, 0.0f);
    t.diffuse = vec4(0.0f, 0.0f, 0.0f, 0.0f);
    t.specular = vec4(0.0f, 0.0f, 0.0f, mat.specular.w);
    t.aniso = vec4(0.0f, 0.0f, 0.0f, 0.0f);  // the layers' lobes are isotropic (their frame is z up)
    return t;
}
KDAR_FN GpuMaterial trBaseInterface(GpuMaterial mat) {
    GpuMaterial b = mat;
    if (mat.kind.x == TR_MAT_COATED) {
        b.kind = uvec4(TR_MAT_DIFFUSE, 0u, 0u, 0u);
    } else {
        b.kind = uvec4(TR_MAT_CONDUCTOR, mat.diffuse.w == 0.0f ? 1u : 0u, 0u, 0u);
        b.specular = vec4(0.0f, 0.0f, 0.0f, mat.diffuse.w);
    }
    b.aniso = vec4(0.0f, 0.0f, 0.0f, 0.0f);
    return b;
}

// bsdf.h's functions take a viewer-facing normal; in the layers' frame (z
// up, out of the coat) that is ±z on wo's side, and `front` is wo above.
KDAR_FN vec3 trLayerNormal(vec3 wo) { return wo.z >= 0.0f ? vec3(0.0f, 0.0f, 1.0f) : vec3(0.0f, 0.0f, -1.0f); }
KDAR_FN vec3 trLayerF(GpuMaterial iface, vec3 wo, vec3 wi) {
    return trBsdf(iface, trLayerNormal(wo), wo, wi, wo.z >= 0.0f);
}
KDAR_FN float trLayerPdf(GpuMaterial iface, vec3 wo, vec3 wi) {
    return trBsdfPdf(iface, trLayerNormal(wo), wo, wi, wo.z >= 0.0f);
}

// The next number of the stream (counter c).
KDAR_FN float trLayerRandom(uint seed, uint stream, INOUT(uint) c) {
    c = c + 1u;
    return rngFloat(seed, stream, c, TR_RNG_LAYERED);
}

// One scattering at an interface from wo: wi, weight f·|cos|/pdf (radiance
// transport) and the density (0 for a smooth interface's delta lobe).
KDAR_FN bool trLayerSample(GpuMaterial iface, vec3 wo, uint seed, uint stream, INOUT(uint) c, OUT(vec3) wi,
                           OUT(vec3) weight, OUT(float) pdf) {
    vec3 n = trLayerNormal(wo);
    bool front = wo.z >= 0.0f;
    float uc = trLayerRandom(seed, stream, c);
    float u1 = trLayerRandom(seed, stream, c);
    float u2 = trLayerRandom(seed, stream, c);
    pdf = 0.0f;
    if (trIsSpecular(iface)) return trSampleSpecular(iface, n, wo, front, uc, wi, weight);
    if (!trSampleBsdf(iface, n, wo, front, u1, u2, uc, wi)) return false;
    pdf = trBsdfPdf(iface, n, wo, wi, front);
    if (!(pdf > 0.0f)) return false;
    weight = trBsdf(iface, n, wo, wi, front) * (abs(wi.z) / pdf);
    return true;
}

KDAR_FN PRECISE float trMax3(vec3 v) { return max(max(v.x, v.y), v.z); }

// The medium between the layers (GpuMaterial::medium): pbrt's σt = 1, so a
// walk along w travels an exponential distance of mean |w.z| in z, and
// scatters with albedo a by the Henyey–Greenstein phase function of g.
KDAR_FN bool trHasMedium(GpuMaterial mat) { return mat.medium.x > 0.0f || mat.medium.y > 0.0f || mat.medium.z > 0.0f; }

// pbrt's HenyeyGreenstein(cos θ, g): (1 − g²) / (4π (1 + g² + 2g cos θ)^(3/2)),
// cos θ between wo and wi (both pointing away from the scattering point).
KDAR_FN PRECISE float trHgPhase(float cosTheta, float g) {
    PRECISE float d = 1.0f + g * g + 2.0f * g * cosTheta;
    if (!(d > 0.0f)) return 0.0f;
    return 0.25f * TR_INV_PI * (1.0f - g * g) / (d * sqrt(d));
}

// pbrt's SampleHenyeyGreenstein: wi about wo by (u1, u2); returns its density
// (the phase function's value: p / pdf = 1).
KDAR_FN PRECISE float trSampleHg(vec3 wo, float g, float u1, float u2, OUT(vec3) wi) {
    PRECISE float cosTheta = 1.0f - 2.0f * u1;
    if (abs(g) >= 1.0e-3f) {
        PRECISE float s = (1.0f - g * g) / (1.0f + g - 2.0f * g * u1);
        cosTheta = -1.0f / (2.0f * g) * (1.0f + g * g - s * s);
    }
    cosTheta = min(max(cosTheta, -1.0f), 1.0f);
    PRECISE float sinTheta = sqrt(max(0.0f, 1.0f - cosTheta * cosTheta));
    PRECISE vec2 sc = trSinCosTurns(u2);
    vec3 t1;
    vec3 t2;
    trTangents(wo, t1, t2);
    wi = trFromLocal(vec3(sinTheta * sc.y, sinTheta * sc.x, cosTheta), t1, t2, wo);
    return trHgPhase(cosTheta, g);
}

// A distance in z travelled along w before the medium scatters: −ln(1 − u)·|w.z|.
KDAR_FN PRECISE float trMediumDepth(float u, vec3 w) {
    return -(trLog2(1.0f - u) * 0.693147181f) * abs(w.z);
}

// f(wo, wi) of a layered material about the viewer-facing normal n.
KDAR_FN vec3 trLayeredF(GpuMaterial mat, vec3 n, vec3 wo, vec3 wi, uint seed, uint stream) {
    vec3 t1;
    vec3 t2;
    trTangents(n, t1, t2);
    vec3 lo = trToLocal(wo, t1, t2, n);
    vec3 li = trToLocal(wi, t1, t2, n);
    if (!(lo.z > 1.0e-7f) || !(li.z > 1.0e-7f)) return vec3(0.0f, 0.0f, 0.0f);
    GpuMaterial top = trCoatInterface(mat);
    GpuMaterial bottom = trBaseInterface(mat);
    bool topSmooth = trIsSpecular(top);
    bool bottomSmooth = trIsSpecular(bottom);
    PRECISE float thickness = mat.k.w;
    uint samples = mat.kind.w;
    uint maxDepth = mat.kind.z;
    bool medium = trHasMedium(mat);
    PRECISE vec3 albedo = trXyz(mat.medium);
    float g = mat.medium.w;
    uint c = 0u;
    PRECISE vec3 f = trLayerF(top, lo, li) * float(samples);
    for (uint s = 0u; s < samples; s = s + 1u) {
        // Into the layer from wo (the walk's start) and from wi (the direction
        // the base's next-event terms leave by), through one sampler call.
        vec3 wos = vec3(0.0f, 0.0f, 0.0f);
        vec3 wosWeight = vec3(0.0f, 0.0f, 0.0f);
        vec3 wis = vec3(0.0f, 0.0f, 0.0f);
        vec3 wisWeight = vec3(0.0f, 0.0f, 0.0f);
        float wisPdf = 0.0f;
        bool entered = true;
        for (uint e = 0u; e < 2u; e = e + 1u) {
            vec3 d = vec3(0.0f, 0.0f, 0.0f);
            vec3 dw = vec3(0.0f, 0.0f, 0.0f);
            float dp = 0.0f;
            bool into = trLayerSample(top, e == 0u ? lo : li, seed, stream, c, d, dw, dp) && d.z < 0.0f;
            entered = entered && into;
            if (e == 0u) {
                wos = d;
                wosWeight = dw;
            } else {
                wis = d;
                wisWeight = dw;
                wisPdf = dp;
            }
        }
        if (!entered) continue;
        PRECISE float eta2 = top.eta.x * top.eta.x;
        wisWeight = wisWeight * eta2;  // importance transport: the 1/η² of radiance undone
        PRECISE vec3 beta = wosWeight;
        PRECISE vec3 w = wos;
        bool atTop = true;
        PRECISE float z = thickness;  // the walk's height (used with a medium)
        for (uint depth = 0u; depth < maxDepth; depth = depth + 1u) {
            PRECISE float bmax = trMax3(beta);
            if (depth > 3u && bmax < 0.25f) {
                PRECISE float q = max(0.0f, 1.0f - bmax);
                if (trLayerRandom(seed, stream, c) < q) break;
                beta = beta / (1.0f - q);
            }
            if (!medium) {
                atTop = !atTop;
                beta = beta * trLayerTr(thickness, w);
            } else {
                // pbrt: a scattering event inside the layer, or the next interface.
                PRECISE float dz = trMediumDepth(trLayerRandom(seed, stream, c), w);
                PRECISE float zp = w.z > 0.0f ? z + dz : z - dz;
                if (zp == z) continue;
                if (zp > 0.0f && zp < thickness) {
                    // Toward wi through the coat along wis, against the phase function's density ...
                    PRECISE float phWis = trHgPhase(trDot(-w, -wis), g);
                    PRECISE float wt = 1.0f;
                    if (!topSmooth) wt = trPowerHeuristic(wisPdf, phWis);
                    f = f + beta * albedo * wisWeight * (phWis * wt * trLayerTr(thickness - zp, wis) / abs(wis.z));
                    // ... then the phase function's direction, and from there out through the coat toward wi.
                    float u1 = trLayerRandom(seed, stream, c);
                    float u2 = trLayerRandom(seed, stream, c);
                    vec3 wp;
                    PRECISE float pp = trSampleHg(-w, g, u1, u2, wp);
                    if (!(pp > 0.0f) || wp.z == 0.0f) continue;
                    beta = beta * albedo;
                    w = wp;
                    z = zp;
                    if (w.z > 0.0f && !topSmooth) {
                        PRECISE vec3 fExit = trLayerF(top, -w, li);
                        if (fExit.x != 0.0f || fExit.y != 0.0f || fExit.z != 0.0f) {
                            PRECISE float wtExit = trPowerHeuristic(pp, trLayerPdf(top, li, -w));
                            f = f + beta * fExit * (trLayerTr(thickness - zp, w) * wtExit);
                        }
                    }
                    continue;
                }
                z = min(max(zp, 0.0f), thickness);
                atTop = z == thickness;
            }
            // At the base: toward wi through the direction it refracts to ...
            if (!atTop && !bottomSmooth) {
                PRECISE float wt = 1.0f;
                if (!topSmooth) wt = trPowerHeuristic(wisPdf, trLayerPdf(bottom, -w, -wis));
                PRECISE vec3 fb = trLayerF(bottom, -w, -wis);
                f = f + beta * fb * (wt * trLayerTr(thickness, wis)) * wisWeight;
            }
            // The scattering (one sampler call for both interfaces): back at
            // the coat from below its reflection (what leaves is not this path).
            GpuMaterial iface = atTop ? top : bottom;
            vec3 next;
            vec3 weight;
            float pdf;
            if (!trLayerSample(iface, -w, seed, stream, c, next, weight, pdf)) break;
            if (atTop && !(next.z < 0.0f)) break;
            beta = beta * weight;
            w = next;
            z = atTop ? thickness : 0.0f;
            // ... and from the base the new direction leaving through the coat toward wi.
            if (!atTop && !topSmooth) {
                PRECISE vec3 fExit = trLayerF(top, -w, li);
                if (fExit.x != 0.0f || fExit.y != 0.0f || fExit.z != 0.0f) {
                    PRECISE float wt = 1.0f;
                    if (!bottomSmooth) wt = trPowerHeuristic(pdf, trLayerPdf(top, li, -w));
                    f = f + beta * fExit * (trLayerTr(thickness, w) * wt);
                }
            }
        }
    }
    return f / float(samples);
}

// A direction from wo by a walk through the layers: wi, its weight
// f·|cos|/pdf, and whether every scattering on the way was a delta lobe.
KDAR_FN bool trLayeredSample(GpuMaterial mat, vec3 n, vec3 wo, uint seed, uint stream, OUT(vec3) wi,
                             OUT(vec3) weight, OUT(bool) delta) {
    vec3 t1;
    vec3 t2;
    trTangents(n, t1, t2);
    vec3 lo = trToLocal(wo, t1, t2, n);
    if (!(lo.z > 1.0e-7f)) return false;
    GpuMaterial top = trCoatInterface(mat);
    GpuMaterial bottom = trBaseInterface(mat);
    PRECISE float thickness = mat.k.w;
    uint maxDepth = mat.kind.z;
    bool medium = trHasMedium(mat);
    PRECISE vec3 albedo = trXyz(mat.medium);
    float g = mat.medium.w;
    PRECISE float z = thickness;
    uint c = 0u;
    // Round 0 is the coat seen from wo (its reflection leaves at once);
    // rounds 1 … maxDepth cross the layer and scatter at the interface
    // reached, one sampler call for all.
    PRECISE vec3 r = vec3(1.0f, 1.0f, 1.0f);
    vec3 w = -lo;
    bool atTop = true;
    delta = true;
    for (uint depth = 0u; depth <= maxDepth; depth = depth + 1u) {
        if (depth > 0u) {
            PRECISE float rr = trMax3(r);
            if (depth > 4u && rr < 0.25f) {  // pbrt's bounce count (depth − 1) beyond 3
                PRECISE float q = max(0.0f, 1.0f - rr);
                if (trLayerRandom(seed, stream, c) < q) return false;
                r = r / (1.0f - q);
            }
            if (w.z == 0.0f) return false;
            if (!medium) {
                atTop = !atTop;
                r = r * trLayerTr(thickness, w);
            } else {  // pbrt: scatter inside the layer (the phase function's direction), or reach an interface
                PRECISE float dz = trMediumDepth(trLayerRandom(seed, stream, c), w);
                PRECISE float zp = w.z > 0.0f ? z + dz : z - dz;
                if (zp == z) return false;
                if (zp > 0.0f && zp < thickness) {
                    float u1 = trLayerRandom(seed, stream, c);
                    float u2 = trLayerRandom(seed, stream, c);
                    vec3 wp;
                    if (!(trSampleHg(-w, g, u1, u2, wp) > 0.0f) || wp.z == 0.0f) return false;
                    r = r * albedo;
                    delta = false;
                    w = wp;
                    z = zp;
                    continue;
                }
                z = min(max(zp, 0.0f), thickness);
                atTop = z == thickness;
            }
        }
        GpuMaterial iface = atTop ? top : bottom;
        vec3 next;
        vec3 bw;
        float pdf;
        if (!trLayerSample(iface, -w, seed, stream, c, next, bw, pdf)) return false;
        r = r * bw;
        delta = delta && trIsSpecular(iface);
        w = next;
        z = atTop ? thickness : 0.0f;
        if (atTop && w.z > 0.0f) {  // out through the coat (the base only reflects)
            weight = r;
            wi = trNormalize(trFromLocal(w, t1, t2, n));
            return true;
        }
    }
    return false;
}

// The density the path integrator's MIS weights use for a layered material:
// pbrt's mixture 0.1 uniform + 0.9 estimate, with the estimate replaced by
// the base's own density (cosine, or the conductor's GGX lobe) mixed half
// and half with a rough coat's lobe. Deterministic and positive above.
KDAR_FN PRECISE float trLayeredPdf(GpuMaterial mat, vec3 n, vec3 wo, vec3 wi) {
    PRECISE float ci = trDot(n, wi);
    PRECISE float co = trDot(n, wo);
    if (!(co > 1.0e-7f) || !(ci > 1.0e-7f)) return 0.0f;
    PRECISE vec3 h = trNormalize(wi + wo);
    PRECISE float nh = trDot(n, h);
    PRECISE float oh = trDot(wo, h);
    PRECISE float base = 0.0f;
    if (mat.kind.x == TR_MAT_COATED) base = ci * TR_INV_PI;
    else if (mat.diffuse.w > 0.0f && oh > 0.0f)
        base = trGgxD(mat.diffuse.w * mat.diffuse.w, nh) * nh / (4.0f * oh);
    PRECISE float p = base;
    if (mat.specular.w > 0.0f && oh > 0.0f)
        p = 0.5f * base + 0.5f * (trGgxD(mat.specular.w * mat.specular.w, nh) * nh / (4.0f * oh));
    return 0.1f * (0.25f * TR_INV_PI) + 0.9f * p;
}

#endif
