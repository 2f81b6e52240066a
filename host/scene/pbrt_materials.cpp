// pbrt_materials.cpp — Material / MakeNamedMaterial bodies: diffuse, conductor,
// coateddiffuse and (approximated) dielectric, reduced to kdar's Material; named
// materials with forward references. Every value the tracer will clamp is
// recorded here, at load time, so that `kdar info` lists what `kdar render` does.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scene/input_file.h"
#include "scene/pbrt_context.h"
#include "scene/pbrt_spectra.h"
#include "scene/suggest.h"

namespace kdar::pbrt {

glm::vec3 colorParam(Context& ctx, ParamList& params, const std::string& name, const glm::vec3& fallback,
                     const SourceLoc& at) {
    SourceLoc pAt = params.where(name, at);
    // A spectrum file (pbrt's .spd: wavelength/value pairs), relative to the
    // scene file, sampled like inline pairs.
    if (const Param* q = params.findConst(name); q && q->type == "spectrum" && !q->strings.empty()) {
        glm::vec3 named;
        const std::string& file = q->strings[0];
        if (!namedSpectrumRgb(file, named) && (file.find('.') != std::string::npos || file.find('/') != std::string::npos)) {
            const std::string path = ctx.resolve(file, pAt, params.context());
            std::string text, why;
            if (!readInput(path, kMaxSpectrumFileBytes, "kdar's limit of 1 MiB for a spectrum file", text, why))
                fail(pAt, params.context() + ": spectrum file \"" + file + "\": " + why);
            const std::vector<double> pairs = parseSpectrumFile(text, why);
            if (pairs.empty()) fail(pAt, params.context() + ": spectrum file \"" + file + "\": " + why);
            ctx.scene.inputFiles.push_back(path);
            params.consume(name);
            ctx.approximate(pAt, "spectrum file \"" + file + "\" sampled at 630/532/465 nm to RGB");
            const glm::vec3 rgb = sampledSpectrumRgb(pairs);
            for (int i = 0; i < 3; ++i) {
                if (!std::isfinite(rgb[i]))
                    fail(pAt, params.context() + ": spectrum file \"" + file + "\": a value beyond single precision");
                if (rgb[i] < 0.0f)
                    fail(pAt, params.context() + ": spectrum file \"" + file + "\": '" + name + "' must not be negative");
            }
            return rgb;
        }
    }
    std::optional<ColorValue> c = params.getColor(name);
    if (!c) return fallback;
    if (!c->approximation.empty()) ctx.approximate(pAt, c->approximation);
    for (int i = 0; i < 3; ++i)
        if (c->rgb[i] < 0.0f) fail(pAt, params.context() + ": '" + name + "' must not be negative");
    return c->rgb;
}

namespace {

glm::vec3 reflectanceParam(Context& ctx, ParamList& params, const std::string& name, const glm::vec3& fallback,
                           const SourceLoc& at) {
    SourceLoc pAt = params.where(name, at);
    glm::vec3 r = colorParam(ctx, params, name, fallback, at);
    if (r.x > 1.0f || r.y > 1.0f || r.z > 1.0f) {
        ctx.approximate(pAt, "'" + name + "' above 1 clamped to 1 (as pbrt does)");
        r = glm::min(r, glm::vec3(1.0f));
    }
    return r;
}

// pbrt's roughness handling: "roughness", or "uroughness"/"vroughness" (averaged
// when they differ: kdar's lobe is isotropic), remapped to alpha = sqrt(r) unless
// "remaproughness" is false. kdar stores alpha.
float roughnessParam(Context& ctx, ParamList& params, const SourceLoc& at) {
    float r = params.getFloat("roughness", 0.0f);
    float u = params.getFloat("uroughness", r);
    float v = params.getFloat("vroughness", r);
    if (u != v) ctx.approximate(params.where("uroughness", at), "anisotropic roughness averaged to an isotropic one");
    float rough = 0.5f * (u + v);
    if (rough < 0.0f) fail(params.where("roughness", at), params.context() + ": roughness must be >= 0");
    bool remap = params.getBool("remaproughness", true);
    const float alpha = remap ? std::sqrt(rough) : rough;
    // The tracer's lobe clamps alpha to [kMinRoughnessAlpha, 1] (toGpuMaterial):
    // a mirror (0, pbrt's default) becomes glossy, and beyond 1 is no rougher.
    const SourceLoc rAt = params.where(params.has("roughness") ? "roughness" : "uroughness", at);
    if (alpha < kMinRoughnessAlpha)
        ctx.approximate(rAt, fmt::format("{}: roughness alpha {:g} clamped to {:g} (kdar has no perfectly specular "
                                         "lobe)",
                                         params.context(), alpha, kMinRoughnessAlpha));
    else if (alpha > 1.0f)
        ctx.approximate(rAt, fmt::format("{}: roughness alpha {:g} clamped to 1", params.context(), alpha));
    return alpha;
}

// An interface IOR (float or spectrum) as its normal-incidence reflectance.
glm::vec3 dielectricF0(Context& ctx, ParamList& params, const SourceLoc& at) {
    glm::vec3 eta = colorParam(ctx, params, "eta", glm::vec3(1.5f), at);
    if (eta.x <= 0.0f || eta.y <= 0.0f || eta.z <= 0.0f)
        fail(params.where("eta", at), params.context() + ": eta must be > 0");
    const glm::vec3 f0 = fresnelNormalIncidence(eta, glm::vec3(0.0f));
    // eta 1 reflects nothing; the tracer then uses the coat of an index-1.5 dielectric.
    if (f0 == glm::vec3(0.0f))
        ctx.approximate(params.where("eta", at), params.context() + ": eta 1 gives a coat that reflects nothing; kdar "
                                                 "uses the reflectance 0.04 of eta 1.5");
    return f0;
}

void ignoreParams(Context& ctx, ParamList& params, std::initializer_list<const char*> names, const std::string& why) {
    for (const char* n : names)
        if (const Param* p = params.consume(n))
            ctx.approximate(p->loc, params.context() + " parameter '" + n + "' ignored (" + why + ")");
}

}  // namespace

int addMaterial(Context& ctx, const std::string& type, ParamList& params, const SourceLoc& at,
                const std::string& name) {
    Material m;
    m.name = name;
    if (type == "diffuse") {
        m.kind = MaterialKind::Diffuse;
        m.reflectance = reflectanceParam(ctx, params, "reflectance", glm::vec3(0.5f), at);
    } else if (type == "conductor") {
        m.kind = MaterialKind::Conductor;
        m.reflectance = glm::vec3(0.0f);
        bool hasR = params.has("reflectance");
        if (hasR && (params.has("eta") || params.has("k")))
            fail(params.where("reflectance", at), params.context() + ": give either \"reflectance\" or \"eta\"/\"k\", not both");
        if (hasR) {
            m.specular = reflectanceParam(ctx, params, "reflectance", glm::vec3(0.0f), at);
            // pbrt-v4's ConductorMaterial: eta 1, k = 2√r / √(1 − r) (r < 1 here: k stays finite).
            const glm::vec3 r = glm::min(m.specular, glm::vec3(0.9999f));
            m.eta = glm::vec3(1.0f);
            m.k = 2.0f * glm::sqrt(r) / glm::sqrt(glm::vec3(1.0f) - r);
        } else {
            glm::vec3 cuEta, cuK;
            namedSpectrumRgb("metal-Cu-eta", cuEta);
            namedSpectrumRgb("metal-Cu-k", cuK);
            if (!params.has("eta") || !params.has("k"))
                ctx.approximate(at, params.context() + ": the default eta/k (pbrt's metal-Cu spectra) replaced by kdar's "
                                                       "built-in RGB values");
            m.eta = colorParam(ctx, params, "eta", cuEta, at);
            m.k = colorParam(ctx, params, "k", cuK, at);
            // The Fresnel term squares and multiplies eta and k: within 1e-6 … 1e6
            // it stays in float's range (every real metal's is within 0.01 … 20).
            for (int c = 0; c < 3; ++c) {
                if (!(m.eta[c] >= 1e-6f && m.eta[c] <= 1e6f))
                    fail(params.where("eta", at), params.context() + ": eta must be in 1e-6 … 1e6");
                if (!(m.k[c] >= 0.0f && m.k[c] <= 1e6f))
                    fail(params.where("k", at), params.context() + ": k must be in 0 … 1e6");
            }
            m.specular = fresnelNormalIncidence(m.eta, m.k);
        }
        m.roughness = roughnessParam(ctx, params, at);
    } else if (type == "coateddiffuse") {
        m.kind = MaterialKind::CoatedDiffuse;
        m.reflectance = reflectanceParam(ctx, params, "reflectance", glm::vec3(0.5f), at);
        m.roughness = roughnessParam(ctx, params, at);
        m.specular = dielectricF0(ctx, params, at);
        ignoreParams(ctx, params, {"thickness", "albedo", "g", "maxdepth", "nsamples"},
                     "kdar's coat is one glossy lobe over the diffuse base");
    } else if (type == "dielectric") {
        m.kind = MaterialKind::Dielectric;
        m.reflectance = glm::vec3(0.0f);
        m.roughness = roughnessParam(ctx, params, at);
        m.specular = dielectricF0(ctx, params, at);
        ctx.approximate(at, "dielectric approximated as a glossy coat over black (no refraction)");
    } else {
        fail(at, "unsupported material type \"" + type +
                     "\" (kdar supports diffuse, conductor, coateddiffuse, dielectric)");
    }
    params.finish();
    ctx.scene.materials.push_back(m);
    return int(ctx.scene.materials.size()) - 1;
}

void defineNamedMaterial(Context& ctx, const std::string& name, ParamList& params, const SourceLoc& at) {
    if (!params.has("type")) fail(at, "MakeNamedMaterial \"" + name + "\" needs a \"string type\" parameter");
    const std::string type = params.getString("type", "");
    if (ctx.namedMaterials.count(name)) fail(at, "MakeNamedMaterial: \"" + name + "\" is already defined");
    const int index = addMaterial(ctx, type, params, params.where("type", at), name);
    auto pending = ctx.pendingMaterials.find(name);
    if (pending == ctx.pendingMaterials.end()) {
        ctx.namedMaterials[name] = index;
        return;
    }
    // Fill the placeholder that earlier shapes already point at.
    const int slot = pending->second.slot;
    ctx.scene.materials[size_t(slot)] = std::move(ctx.scene.materials.back());
    ctx.scene.materials.pop_back();
    ctx.namedMaterials[name] = slot;
    ctx.pendingMaterials.erase(pending);
}

void useNamedMaterial(Context& ctx, const std::string& name, const SourceLoc& at) {
    auto it = ctx.namedMaterials.find(name);
    if (it != ctx.namedMaterials.end()) {
        ctx.gs.material = it->second;
        return;
    }
    auto pending = ctx.pendingMaterials.find(name);
    if (pending == ctx.pendingMaterials.end()) {
        Material placeholder;
        placeholder.name = name;
        ctx.scene.materials.push_back(placeholder);
        pending = ctx.pendingMaterials
                      .emplace(name, PendingMaterial{int(ctx.scene.materials.size()) - 1, at, ctx.includeChain()})
                      .first;
    }
    ctx.gs.material = pending->second.slot;
}

void checkNamedMaterialsDefined(const Context& ctx) {
    // The earliest use in the file order is reported (std::map orders by name).
    const PendingMaterial* first = nullptr;
    std::string firstName;
    for (const auto& [name, p] : ctx.pendingMaterials)
        if (!first || p.slot < first->slot) first = &p, firstName = name;
    if (!first) return;
    std::vector<std::string> known;
    for (const auto& [name, index] : ctx.namedMaterials) known.push_back(name);
    throw Error(first->at.str() + ": NamedMaterial: unknown material \"" + firstName +
                "\" (no MakeNamedMaterial defines it in the scene)" + didYouMean(firstName, known) +
                first->includeChain);
}

}  // namespace kdar::pbrt
