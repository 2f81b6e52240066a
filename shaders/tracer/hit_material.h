// hit_material.h — the material a path vertex shades with: mixes resolved,
// textured parameters evaluated at the hit and rewritten as the host writes
// given values (roughness rules, a conductor's index from its reflectance), and
// the shading normal a normal map or bump mapping makes. Part of shading.h
// (included by it).
//
// Needs, supplied by the includer: the buffers kdarInstances, kdarTriangles,
// kdarMaterials, kdarImages and kdarTexOps.
#ifndef KDAR_TRACER_HIT_MATERIAL_H
#define KDAR_TRACER_HIT_MATERIAL_H
#include "../prelude.h"
#include "scene_abi.h"
#include "features.h"
#include "tmath.h"
#include "ray.h"
#include "bsdf.h"
#include "texture.h"
#include "surface.h"

#define TR_MIX_DEPTH 8u  // the most nested mix materials resolved (the host refuses deeper or cyclic ones)

// x clamped to [0, 1], NaN to 0 (an ordered comparison: the same on both devices,
// where min/max of a NaN need not be).
KDAR_FN float trClamp01(float x) { return x > 0.0f ? min(x, 1.0f) : 0.0f; }

// The material a path vertex shades with: mixes resolved by u (one uniform
// number per vertex, rescaled at each level so nested mixes stay independent).
// Material kind.z is chosen with probability 1 − amount, kind.w with amount;
// a textured amount (tex2.xy) is evaluated at the hit, clamped to [0, 1] as
// pbrt's MixMaterial does (amount ≤ 0: the first, ≥ 1: the second).
KDAR_FN uint trResolveMaterial(uint m, float u, TrHit hit, vec3 p, vec3 ng, float time) {
    PRECISE float r = u;
    bool haveUv = false;
    vec2 uv = vec2(0.0f, 0.0f);
    for (uint level = 0u; level < TR_MIX_DEPTH; level = level + 1u) {
        if (kdarMaterials[m].kind.x != TR_MAT_MIX) break;
        PRECISE float amount = kdarMaterials[m].diffuse.x;
        if (kdarMaterials[m].tex2.y != 0u) {
            if (!haveUv) uv = trSurfaceUv(hit, p, time);
            haveUv = true;
            amount = trClamp01(trEvalTexture(kdarMaterials[m].tex2.x, kdarMaterials[m].tex2.y, trTexCtx(uv, p, ng), true).x);
            if (amount < 1.17549435e-38f) amount = 0.0f;  // no denormal divides r
        }
        if (r < amount) {
            m = kdarMaterials[m].kind.w;
            r = r / amount;
        } else {
            m = kdarMaterials[m].kind.z;
            r = (r - amount) / (1.0f - amount);
        }
    }
    return m;
}

// A textured roughness alpha a at a hit, by the host's rules for a given one
// (gpu_scene.cpp toGpuMaterial): below TR_SMOOTH_ALPHA the lobe is a delta,
// else a is clamped to [TR_MIN_ALPHA, 1] (NaN: smooth).
KDAR_FN bool trAlphaIsSmooth(float a) { return !(a >= TR_SMOOTH_ALPHA); }
KDAR_FN float trClampAlpha(float a) { return a > TR_MIN_ALPHA ? min(a, 1.0f) : TR_MIN_ALPHA; }

// Material m at a hit, its textures evaluated there: reflectances clamped to
// [0, 1], as pbrt's materials clamp theirs; a conductor's reflectance r
// becomes its index as pbrt-v4's ConductorMaterial makes it (eta 1,
// k = 2√r / √(1 − r), r ≤ 0.9999; a coated conductor's relative to its coat,
// as the host's conductorIndex); roughness alphas by trAlphaIsSmooth /
// trClampAlpha.
KDAR_FN GpuMaterial trShadingMaterial(uint m, TrHit hit, vec3 p, vec3 ng, float time) {
    GpuMaterial mat = kdarMaterials[m];
    if (!TR_HAS(TR_F_TEXTURES) || (mat.tex.y == 0u && mat.tex.w == 0u && mat.tex2.y == 0u && mat.tex2.w == 0u &&
                                   mat.tex4.y == 0u && mat.tex4.w == 0u))
        return mat;
    TrTexCtx at = trTexCtx(trSurfaceUv(hit, p, time), p, ng);
    // The material's programs in turn through one call (the kernels inline
    // every call site of the texture code): 0 reflectance, 1 transmittance,
    // 2 the lobe's alpha, 3 a coated conductor's base alpha, 4 a coat's
    // thickness, 5 the anisotropic lobe's vroughness alpha.
    vec3 value[6];
    KDAR_DONT_UNROLL for (uint i = 0u; i < 6u; i = i + 1u) {
        uint first = i == 0u ? mat.tex.x : (i == 1u ? mat.tex.z : (i == 2u ? mat.tex2.x : (i == 3u ? mat.tex2.z : (i == 4u ? mat.tex4.x : mat.tex4.z))));
        uint count = i == 0u ? mat.tex.y : (i == 1u ? mat.tex.w : (i == 2u ? mat.tex2.y : (i == 3u ? mat.tex2.w : (i == 4u ? mat.tex4.y : mat.tex4.w))));
        value[i] = count != 0u ? trEvalTexture(first, count, at, true) : vec3(0.0f, 0.0f, 0.0f);
    }
    bool conductor = mat.kind.x == TR_MAT_CONDUCTOR || mat.kind.x == TR_MAT_COATED_CONDUCTOR;
    if (mat.tex.y != 0u) {
        vec3 t = value[0];
        PRECISE vec3 r = vec3(trClamp01(t.x), trClamp01(t.y), trClamp01(t.z));
        if (conductor) {
            mat.specular = vec4(r.x, r.y, r.z, mat.specular.w);
            r = vec3(min(r.x, 0.9999f), min(r.y, 0.9999f), min(r.z, 0.9999f));
            PRECISE vec3 k = vec3(2.0f * sqrt(r.x) / sqrt(1.0f - r.x), 2.0f * sqrt(r.y) / sqrt(1.0f - r.y),
                                  2.0f * sqrt(r.z) / sqrt(1.0f - r.z));
            PRECISE vec3 eta = vec3(1.0f, 1.0f, 1.0f);
            if (mat.kind.x == TR_MAT_COATED_CONDUCTOR) {  // relative to each channel's coat index
                PRECISE vec3 coat = trXyz(mat.coatEta);
                eta = vec3(1.0f / coat.x, 1.0f / coat.y, 1.0f / coat.z);
                k = vec3(k.x / coat.x, k.y / coat.y, k.z / coat.z);
            }
            mat.eta = vec4(eta.x, eta.y, eta.z, mat.eta.w);
            mat.k = vec4(k.x, k.y, k.z, mat.k.w);
        } else {
            mat.diffuse = vec4(r.x, r.y, r.z, mat.diffuse.w);
        }
    }
    if (mat.tex.w != 0u) {
        vec3 t = value[1];
        mat.specular = vec4(trClamp01(t.x), trClamp01(t.y), trClamp01(t.z), mat.specular.w);
    }
    bool layered = mat.kind.x == TR_MAT_COATED || mat.kind.x == TR_MAT_COATED_CONDUCTOR;
    if (mat.tex2.y != 0u) {  // the lobe's (a coat's) alpha
        PRECISE float a = value[2].x;
        bool isSmooth = trAlphaIsSmooth(a);
        mat.specular.w = layered && isSmooth ? 0.0f : trClampAlpha(a);
        // A textured pair (tex4.zw: conductor, dielectric): the lobe along the
        // tangent takes a, across it b, as the host sets constant ones
        // (gpu_scene.cpp toGpuMaterial): smooth when both are (pbrt-v4's
        // EffectivelySmooth), each clamped alike, isotropic when they then agree.
        if (mat.tex4.w != 0u) {
            PRECISE float b = value[5].x;
            isSmooth = isSmooth && trAlphaIsSmooth(b);
            PRECISE float cb = trClampAlpha(b);
            mat.aniso = vec4(mat.aniso.x, mat.aniso.y, mat.aniso.z, cb == mat.specular.w ? 0.0f : cb);
        }
        if (!layered) mat.kind.y = isSmooth ? 1u : 0u;
    }
    if (mat.tex2.w != 0u) {  // a coated conductor's base alpha
        PRECISE float a = value[3].x;
        mat.diffuse.w = trAlphaIsSmooth(a) ? 0.0f : trClampAlpha(a);
    }
    if (mat.tex4.y != 0u) {  // a coat's thickness: negative and NaN are 0 (no layer), capped far beyond opaque
        PRECISE float t = value[4].x;
        mat.k.w = t >= 1.17549435e-38f ? min(t, 1.0e30f) : 0.0f;
        // No layer, no medium: as the host writes a given thickness of 0.
        if (mat.k.w == 0.0f) mat.medium = vec4(0.0f, 0.0f, 0.0f, 0.0f);
    }
    // A coated conductor is a delta material when both its layers are smooth
    // and no medium scatters between them.
    if (mat.kind.x == TR_MAT_COATED_CONDUCTOR && (mat.tex2.y != 0u || mat.tex2.w != 0u || mat.tex4.y != 0u))
        mat.kind.y = mat.specular.w == 0.0f && mat.diffuse.w == 0.0f && !trHasMedium(mat) ? 1u : 0u;
    return mat;
}

#define TR_BUMP_DELTA 0.0005f  // pbrt-v4's du and dv where it has no ray differentials (kdar never has)

// pbrt-v4's BumpMap and NormalMap: the shading normal that material m's
// displacement (tex3.xy) or normal map (tex3.zw; pbrt-v4 takes the map where
// both are given) gives a hit of unperturbed shading normal ns, turned to ng's
// side. Its textures are looked up in one loop (one copy of the texture code
// in the kernel): the displacement d at the hit's (u, v) and at (u + du, v),
// (u, v + dv) (the point moved by du·dpdu, dv·dpdv alike, as pbrt's shifted
// contexts), or the map's value.
//
// Bump: dpdu' = dpdu + (d(u + du) − d)/du · ns + d · dndu (v alike), the
// normal normalize(dpdu' × dpdv'): that of the surface p + d·ns to first order
// (exactly, for d linear in u, v).
//
// Normal map: the map's 2·rgb − 1 (linear, repeat, bilinear), normalised, is
// the normal in the frame x = dpdu/|dpdu|, y = ns × x, z = ns (pbrt's
// Frame::FromXZ); pbrt then rebuilds dpdu' = dpdu − (dpdu·n) n, dpdv' = n ×
// dpdu' and takes normalize(dpdu' × dpdv'): n itself up to rounding, which this
// follows (the lengths pbrt restores do not change the direction). A map value
// of (½, ½, ½), a dpdu of 0 (a sphere's pole) or along n keeps ns.
// dpdu, dpdv, dndu, dndv: the hit's trSurfaceDerivatives (the caller's one call
// serves the anisotropic lobe's tangent too).
KDAR_FN vec3 trPerturbedNormal(GpuMaterial m, TrHit hit, vec3 p, float time, vec3 ng, vec3 ns, vec3 dpdu, vec3 dpdv,
                               vec3 dndu, vec3 dndv) {
    vec2 uv = trSurfaceUv(hit, p, time);
    bool mapped = m.tex3.w != 0u;
    vec3 value[3];
    KDAR_DONT_UNROLL for (uint i = 0u; i < (mapped ? 1u : 3u); i = i + 1u) {
        PRECISE vec2 at = vec2(i == 1u ? uv.x + TR_BUMP_DELTA : uv.x, i == 2u ? uv.y + TR_BUMP_DELTA : uv.y);
        PRECISE vec3 pAt = i == 1u ? p + dpdu * TR_BUMP_DELTA : (i == 2u ? p + dpdv * TR_BUMP_DELTA : p);
        value[i] = trEvalTexture(mapped ? m.tex3.z : m.tex3.x, mapped ? m.tex3.w : m.tex3.y, trTexCtx(at, pAt, ng), true);
    }
    PRECISE vec3 n;
    if (mapped) {
        PRECISE vec3 c = value[0] * 2.0f - vec3(1.0f, 1.0f, 1.0f);
        // (½, ½, ½) looked up bilinearly is 0 within rounding (~1e-8), not a direction.
        if (!(trMaxAbs3(c) > 1.0e-6f) || !(trMaxAbs3(dpdu) > 1.0e-18f)) return ns;
        c = trNormalize(c);
        PRECISE vec3 x = trNormalize(dpdu);
        PRECISE vec3 nm = (x * c.x + trCross(ns, x) * c.y) + ns * c.z;
        PRECISE vec3 bu = dpdu - nm * trDot(dpdu, nm);
        if (!(trMaxAbs3(bu) > 1.0e-18f)) return ns;
        bu = trNormalize(bu);
        n = trCross(bu, trNormalize(trCross(nm, bu)));
        if (!(trMaxAbs3(n) > 1.0e-18f)) return ns;
    } else {
        PRECISE float d = value[0].x;
        PRECISE vec3 bu = dpdu + ns * ((value[1].x - d) / TR_BUMP_DELTA) + dndu * d;
        PRECISE vec3 bv = dpdv + ns * ((value[2].x - d) / TR_BUMP_DELTA) + dndv * d;
        n = trCross(bu, bv);
        if (!(trMaxAbs3(n) > 1.0e-18f) || !(trMaxAbs3(n) < 1.0e18f)) return ns;
    }
    n = trNormalize(n);
    return trDot(n, ng) < 0.0f ? -n : n;
}

// The unit tangent of an anisotropic lobe at a hit of shading normal n: dpdu
// made perpendicular to n (pbrt-v4's BSDF frame, Frame::FromXZ(dpdus, ns)); where
// dpdu vanishes or lies along n (a sphere's pole), any tangent (trTangents).
// With bump mapping pbrt's dpdu moves with the normal by d·dndu too: kdar takes
// the unbumped dpdu, a difference of the bump's second order.
KDAR_FN vec3 trShadingTangent(vec3 dpdu, vec3 n) {
    PRECISE vec3 t = dpdu - n * trDot(dpdu, n);
    if (trMaxAbs3(t) > 1.0e-18f) return trNormalize(t);
    vec3 t1;
    vec3 t2;
    trTangents(n, t1, t2);
    return t1;
}

#endif
