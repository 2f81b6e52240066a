// trace_features.cpp — see trace_features.h. Each rule reads the same fields
// as the guarded code (features.h's TR_HAS sites), so a feature is present
// whenever one of its guards could be true.
#include "tracer/trace_features.h"

#include "tracer/gpu_scene.h"

namespace kdar {

namespace {
template <class Vec4>
bool differ(const Vec4& v) {
    return v.x != v.y || v.y != v.z;
}
}  // namespace

std::uint32_t traceFeatures(const GpuScene& g) {
    std::uint32_t f = 0;
    if (g.info.path.x > 1u) f |= TR_F_BOUNCES;
    // (areaLights and texOps hold one unused element when empty: the counts tell.)
    if (g.info.counts.z > 0u) f |= TR_F_AREA_LIGHTS;
    if (g.camera.motion.times.w != 0.0f) f |= TR_F_MOTION;
    if (g.camera.shutter.w == TR_CAMERA_REALISTIC) f |= TR_F_REALISTIC;
    for (const shader::GpuInstance& i : g.instances) {
        if (i.shade.w != 0u) f |= TR_F_ALPHA;
        if (i.motion.times.w != 0.0f) f |= TR_F_MOTION;
        f |= i.geom.x == TR_SHAPE_TRIANGLES ? TR_F_TRIANGLES : TR_F_QUADRICS;
    }
    for (const shader::GpuMaterial& m : g.materials) {
        const std::uint32_t kind = m.kind.x;
        const bool layered = kind == TR_MAT_COATED || kind == TR_MAT_COATED_CONDUCTOR;
        const bool glassy = kind == TR_MAT_DIELECTRIC || kind == TR_MAT_THIN_DIELECTRIC;
        if (layered) f |= TR_F_LAYERED;
        // The programs hit_material.h's trShadingMaterial evaluates (its guard's
        // own test); bump maps, mix amounts and alpha masks have their own features.
        if (m.tex.y != 0u || m.tex.w != 0u || m.tex2.y != 0u || m.tex2.w != 0u || m.tex4.y != 0u || m.tex4.w != 0u)
            f |= TR_F_TEXTURES;
        if (kind == TR_MAT_MIX) f |= TR_F_MIX;
        // shading.h: the index of a glassy material is eta, of a coat coatEta
        // (no texture changes either: hit_material.h rewrites conductors' only).
        if ((glassy && differ(m.eta)) || (layered && differ(m.coatEta))) f |= TR_F_DISPERSION;
        // Bump and normal maps (tex3), a constant anisotropic pair (aniso.w) or
        // a textured one (tex4.w), which makes aniso.w per hit.
        if (m.tex3.y != 0u || m.tex3.w != 0u || m.aniso.w > 0.0f || m.tex4.w != 0u) f |= TR_F_BUMP_ANISO;
    }
    for (const shader::GpuLight& l : g.lights) {
        const std::uint32_t kind = l.kind.x;
        if (kind == TR_LIGHT_SPOT || kind == TR_LIGHT_GONIOMETRIC || kind == TR_LIGHT_PROJECTION)
            f |= TR_F_SHAPED_LIGHTS;
        if (kind == TR_LIGHT_IMAGE) f |= TR_F_ENV_IMAGE;
    }
    return f;
}

std::string traceFeatureNames(std::uint32_t f) {
    static constexpr struct {
        std::uint32_t bit;
        const char* name;
    } kNames[] = {{TR_F_TEXTURES, "textures"},       {TR_F_ALPHA, "alpha"},
                  {TR_F_LAYERED, "layered"},         {TR_F_BOUNCES, "bounces"},
                  {TR_F_MIX, "mix"},                 {TR_F_DISPERSION, "dispersion"},
                  {TR_F_BUMP_ANISO, "bump-aniso"},   {TR_F_SHAPED_LIGHTS, "shaped-lights"},
                  {TR_F_ENV_IMAGE, "env-image"},     {TR_F_AREA_LIGHTS, "area-lights"},
                  {TR_F_MOTION, "motion"},           {TR_F_REALISTIC, "realistic"},
                  {TR_F_QUADRICS, "quadrics"},       {TR_F_TRIANGLES, "triangles"}};
    std::string s;
    for (const auto& n : kNames)
        if (f & n.bit) s += (s.empty() ? "" : ", ") + std::string(n.name);
    return s.empty() ? "none" : s;
}

}  // namespace kdar
