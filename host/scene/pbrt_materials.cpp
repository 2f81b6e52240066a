// pbrt_materials.cpp — Material / MakeNamedMaterial bodies: diffuse, conductor,
// coateddiffuse, coatedconductor, dielectric, diffusetransmission and mix,
// reduced to kdar's Material; named materials with forward references (shapes
// and mixes). Every value the tracer will clamp is recorded here, at load time,
// so that `kdar info` lists what `kdar render` does.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scene/input_file.h"
#include "scene/pbrt_context.h"
#include "scene/cie.h"
#include "scene/conductor_fit.h"
#include "scene/pbrt_spectra.h"
#include "scene/suggest.h"

namespace kdar::pbrt {

namespace {

// A spectrum's RGB may leave the sRGB gamut (a saturated colour): its
// negative components are clamped to 0 (recorded).
glm::vec3 inGamut(Context& ctx, const SourceLoc& at, const std::string& context, const std::string& name,
                  const Param* p, glm::vec3 rgb) {
    const bool spectral = p && (p->type == "spectrum" || p->type == "blackbody");
    if (!spectral || !(rgb.x < 0.0f || rgb.y < 0.0f || rgb.z < 0.0f)) return rgb;
    ctx.approximate(at, fmt::format("{}: '{}' is outside the sRGB gamut (rgb {:g} {:g} {:g}): its negative "
                                    "components clamped to 0",
                                    context, name, rgb.x, rgb.y, rgb.z));
    return glm::max(rgb, glm::vec3(0.0f));
}

}  // namespace

glm::vec3 colorParam(Context& ctx, ParamList& params, const std::string& name, const glm::vec3& fallback,
                     const SourceLoc& at, SpectrumRole role, std::vector<double>* pairsOut) {
    SourceLoc pAt = params.where(name, at);
    // A spectrum file (pbrt's .spd: wavelength/value pairs), relative to the
    // scene file, converted like inline pairs.
    if (const Param* q = params.findConst(name); q && q->type == "spectrum" && !q->strings.empty()) {
        const std::string& file = q->strings[0];
        if (namedSpectrumPairs(file).empty() && !standardIlluminant(file) &&
            (file.find('.') != std::string::npos || file.find('/') != std::string::npos)) {
            const std::string path = ctx.resolve(file, pAt, params.context());
            std::string text, why;
            if (!readInput(path, kMaxSpectrumFileBytes, "kdar's limit of 1 MiB for a spectrum file", text, why))
                fail(pAt, params.context() + ": spectrum file \"" + file + "\": " + why);
            const std::vector<double> pairs = parseSpectrumFile(text, why);
            if (pairs.empty()) fail(pAt, params.context() + ": spectrum file \"" + file + "\": " + why);
            ctx.scene.inputFiles.push_back(path);
            const Param* used = params.consume(name);
            for (size_t i = 1; i < pairs.size(); i += 2)
                if (pairs[i] < 0.0)
                    fail(pAt, params.context() + ": spectrum file \"" + file + "\": '" + name + "' must not be negative");
            const SpectrumFn f = piecewiseLinear(pairs);
            const glm::vec3 rgb = spectrumRgb(f, role);
            if (pairsOut) *pairsOut = pairs;
            for (int i = 0; i < 3; ++i) {
                if (std::isnan(rgb[i]) && role == SpectrumRole::Illuminant)
                    fail(pAt, params.context() + ": spectrum file \"" + file + "\": '" + name +
                                  "' has no luminance: the light would emit nothing");
                if (!std::isfinite(rgb[i]))
                    fail(pAt, params.context() + ": spectrum file \"" + file + "\": a value beyond single precision");
            }
            return inGamut(ctx, pAt, params.context(), name, used, rgb);
        }
    }
    const Param* q = params.findConst(name);
    const bool spectral = q && (q->type == "spectrum" || q->type == "blackbody");
    if (spectral && q->strings.empty())
        for (size_t i = 1; i < q->numbers.size(); i += 2)
            if (q->numbers[i] < 0.0) fail(pAt, params.context() + ": '" + name + "' must not be negative");
    std::optional<ColorValue> c = params.getColor(name, role);
    if (!c) return fallback;
    if (pairsOut) *pairsOut = c->pairs;
    if (spectral) return inGamut(ctx, pAt, params.context(), name, q, c->rgb);
    for (int i = 0; i < 3; ++i)
        if (c->rgb[i] < 0.0f) fail(pAt, params.context() + ": '" + name + "' must not be negative");
    return c->rgb;
}

namespace {

// A colour times `scale`, clamped to 1 as pbrt clamps reflectances (recorded).
glm::vec3 reflectanceParam(Context& ctx, ParamList& params, const std::string& name, const glm::vec3& fallback,
                           const SourceLoc& at, float scale = 1.0f) {
    SourceLoc pAt = params.where(name, at);
    glm::vec3 r = colorParam(ctx, params, name, fallback, at) * scale;
    if (r.x > 1.0f || r.y > 1.0f || r.z > 1.0f) {
        // pbrt-v4's materials clamp a reflectance (spectra, textures, a scale) to
        // [0, 1]; an rgb one above 1 its parser refuses ("has > 1 component").
        const Param* q = params.findConst(name);
        const bool rgbAboveOne = q && q->type == "rgb" && scale == 1.0f;
        ctx.approximate(pAt, "'" + name + "' above 1 clamped to 1 " +
                                 (rgbAboveOne ? std::string("(pbrt-v4 refuses an rgb reflectance above 1)")
                                              : std::string("(as pbrt-v4's materials clamp it)")));
        r = glm::min(r, glm::vec3(1.0f));
    }
    return r;
}

// A reflectance (or transmittance) given as a value or as a spectrum texture
// (then `texture` is its index, times `scale` where that is not 1).
glm::vec3 reflectanceOrTexture(Context& ctx, ParamList& params, const std::string& name, const glm::vec3& fallback,
                               const SourceLoc& at, int& texture, float scale = 1.0f) {
    texture = textureParam(ctx, params, name, false);
    if (texture < 0) return reflectanceParam(ctx, params, name, fallback, at, scale);  // pbrt clamps scale·r
    if (scale != 1.0f) {
        texture = scaledTexture(ctx, texture, scale);
        checkTextureSize(ctx, texture, params.where(name, at), params.context());
    }
    return fallback;
}

bool isTextureParam(const ParamList& params, const std::string& name) {
    const Param* p = params.findConst(name);
    return p && p->type == "texture";
}

// Two float textures that always take the same value (the same one, or equal constants).
bool sameFloatTexture(const std::vector<Texture>& textures, int a, int b) {
    if (a == b) return true;
    const Texture &x = textures[size_t(a)], &y = textures[size_t(b)];
    return x.kind == TextureKind::Constant && y.kind == TextureKind::Constant && x.value.x == y.value.x;
}

// The texture of alpha for a textured roughness (see roughnessParam), or -1
// when none of prefix's roughness parameters is a texture. With `vTexture`
// (a material whose lobe can be anisotropic), a uroughness ≠ vroughness pair
// stays two textures: u's alpha returned, v's in *vTexture (else -1).
int texturedRoughness(Context& ctx, ParamList& params, const SourceLoc& at, const std::string& prefix,
                      int* vTexture = nullptr) {
    if (vTexture) *vTexture = -1;
    const std::string rName = prefix + "roughness", uName = prefix + "uroughness", vName = prefix + "vroughness";
    if (!isTextureParam(params, rName) && !isTextureParam(params, uName) && !isTextureParam(params, vName)) return -1;
    const std::string first = isTextureParam(params, rName) ? rName : isTextureParam(params, uName) ? uName : vName;
    const SourceLoc tAt = params.where(first, at);
    const int r = textureOperand(ctx, params, rName, true, 0.0f, at);
    const int u = params.has(uName) ? textureOperand(ctx, params, uName, true, 0.0f, at) : r;
    const int v = params.has(vName) ? textureOperand(ctx, params, vName, true, 0.0f, at) : r;
    const bool pair = !sameFloatTexture(ctx.scene.textures, u, v);
    int rough = u;
    if (pair && !vTexture) {
        ctx.approximate(params.where(uName, at),
                        params.context() + ": anisotropic " + prefix + "roughness averaged to an isotropic one");
        rough = derivedFloatTexture(ctx, TextureKind::Mix, u, v, floatConstantTexture(ctx, 0.5f));
    }
    // Each roughness texture's alpha (pbrt's remap a texture op), its negative
    // values the float parameter's error, its clamps recorded.
    const auto alphaOf = [&](int r, const std::string& name) {
        if (const auto raw = textureValues(ctx.scene.textures, r))
            for (float x : *raw)
                if (!(x >= 0.0f))
                    fail(tAt, fmt::format("{}: {} must be >= 0 (the texture takes {:g})", params.context(), name,
                                          double(x)));
        const int alpha = params.getBool("remaproughness", true) ? derivedFloatTexture(ctx, TextureKind::Sqrt, r) : r;
        checkTextureSize(ctx, alpha, tAt,
                         params.context() + " (its " + name + (pair && !vTexture ? ", remapped and averaged)" : ", remapped)"));
        const auto values = textureValues(ctx.scene.textures, alpha);
        if (!values) {
            ctx.approximate(tAt, fmt::format("{}: textured {}: where its alpha is above 1 it is clamped to 1 "
                                             "(kdar's microfacet lobe; below {:g} a perfect specular lobe, as pbrt's{})",
                                             params.context(), name, kSmoothRoughnessAlpha,
                                             pair && vTexture ? "; one alpha of the pair below it takes it while "
                                                                "the other is above" : ""));
            return alpha;
        }
        for (float a : *values)  // the values it takes: each clamp named, as a given roughness's
            if (a > 1.0f)
                ctx.approximate(tAt, fmt::format("{}: textured {} alpha {:g} clamped to 1 (kdar's microfacet "
                                                 "lobe is no wider)",
                                                 params.context(), name, a));
        return alpha;
    };
    if (!(pair && vTexture)) return alphaOf(rough, prefix + "roughness");
    // The anisotropic lobe's two alphas, per hit (shaders/tracer/hit_material.h).
    *vTexture = alphaOf(v, vName);
    const int uAlpha = alphaOf(u, uName);
    // As a given pair's (roughnessParam): one alpha below the lobe's least while
    // the other is not smooth takes the least, recorded where the values tell.
    const auto uv = textureValues(ctx.scene.textures, uAlpha), vv = textureValues(ctx.scene.textures, *vTexture);
    if (uv && vv && !uv->empty() && !vv->empty()) {
        const auto [uLo, uHi] = std::minmax_element(uv->begin(), uv->end());
        const auto [vLo, vHi] = std::minmax_element(vv->begin(), vv->end());
        if ((*uLo < kMinRoughnessAlpha && *vHi >= kSmoothRoughnessAlpha) ||
            (*vLo < kMinRoughnessAlpha && *uHi >= kSmoothRoughnessAlpha))
            ctx.approximate(tAt, fmt::format("{}: textured {}roughness: an alpha below {:g} is raised to it where the "
                                             "other is not (kdar's anisotropic lobe is no narrower along one axis)",
                                             params.context(), prefix, kMinRoughnessAlpha));
    }
    return uAlpha;
}

// pbrt's roughness handling: "roughness", or "uroughness"/"vroughness" (averaged
// when they differ: kdar's lobe is isotropic), remapped to alpha = sqrt(r) unless
// "remaproughness" is false. kdar stores alpha. `smooth` (when given: a material
// with a delta lobe) is set below pbrt's "effectively smooth" alpha.
// `prefix` names a layer's parameters ("interface.", "conductor.").
//
// Float textures ("texture roughness", …; a number beside one becomes a
// constant) give `texture`: a texture of alpha (the averaging and pbrt's remap
// are texture ops), smoothness and clamps decided per hit (shading.h
// trShadingMaterial, by the same rules); the clamps are recorded unless every
// value the texture can take is free of them.
float roughnessParam(Context& ctx, ParamList& params, const SourceLoc& at, bool* smooth, const std::string& prefix,
                     int* texture, float* alphaV = nullptr, int* vTexture = nullptr) {
    if (alphaV) *alphaV = -1.0f;
    *texture = texturedRoughness(ctx, params, at, prefix, vTexture);
    if (*texture >= 0) {
        *smooth = false;
        return 0.0f;
    }
    float r = params.getFloat(prefix + "roughness", 0.0f);
    float u = params.getFloat(prefix + "uroughness", r);
    float v = params.getFloat(prefix + "vroughness", r);
    const bool anisotropic = u != v && alphaV;  // kept as two alphas (bsdf.h), else averaged
    if (u != v && !alphaV)
        ctx.approximate(params.where(prefix + "uroughness", at),
                        params.context() + ": anisotropic " + prefix + "roughness averaged to an isotropic one");
    const float rough = anisotropic ? u : 0.5f * (u + v);
    for (const char* name : {"roughness", "uroughness", "vroughness"})
        if (params.has(prefix + name) && !(params.getFloat(prefix + name, 0.0f) >= 0.0f))
            fail(params.where(prefix + name, at), params.context() + ": " + prefix + name + " must be >= 0");
    if (!(rough >= 0.0f)) fail(params.where(prefix + "roughness", at), params.context() + ": roughness must be >= 0");
    bool remap = params.getBool("remaproughness", true);
    const float alpha = remap ? std::sqrt(rough) : rough;
    const float alphaY = anisotropic ? (remap ? std::sqrt(v) : v) : alpha;
    // pbrt-v4's EffectivelySmooth: both alphas below the threshold.
    if (smooth) *smooth = std::max(alpha, alphaY) < kSmoothRoughnessAlpha;
    if (smooth && *smooth) return alpha;
    // The tracer's lobe takes every alpha from pbrt's smooth threshold up
    // (kMinRoughnessAlpha; an anisotropic lobe's smaller alpha too); beyond 1
    // it is no rougher (toGpuMaterial).
    const SourceLoc rAt = params.where(prefix + (params.has(prefix + "roughness") ? "roughness" : "uroughness"), at);
    if (alpha > 1.0f)
        ctx.approximate(rAt, fmt::format("{}: {}roughness alpha {:g} clamped to 1", params.context(), prefix, alpha));
    if (anisotropic) {
        const SourceLoc vAt = params.where(prefix + "vroughness", at);
        if (alphaY > 1.0f)
            ctx.approximate(vAt, fmt::format("{}: {}vroughness alpha {:g} clamped to 1", params.context(), prefix, alphaY));
        if (std::min(alpha, alphaY) < kMinRoughnessAlpha)
            ctx.approximate(alpha < alphaY ? rAt : vAt,
                            fmt::format("{}: {}roughness alpha {:g} raised to {:g} (kdar's anisotropic lobe is "
                                        "no narrower along one axis)",
                                        params.context(), prefix, double(std::min(alpha, alphaY)),
                                        double(kMinRoughnessAlpha)));
        *alphaV = alphaY;
    }
    return alpha;
}

// A conductor's complex index from "reflectance" (pbrt-v4's conversion: eta 1,
// k = 2√r / √(1 − r)) or "eta"/"k" (default metal-Cu); `prefix` "conductor."
// for coatedconductor's base, whose index is relative to the coat's:
// divided by `relativeTo` (pbrt-v4 divides the spectra). Sets m.eta, m.k and
// m.specular (F at normal incidence, of the index before the division).
// Spectra (tabulated: inline, named, from a file) are fitted per channel to
// pbrt's film response (conductor_fit.h); the fit is recorded only where it is
// off by more than 0.01 (a colour outside the sRGB gamut, gold's red).
void conductorIndex(Context& ctx, ParamList& params, const SourceLoc& at, Material& m, const std::string& prefix,
                    float relativeTo = 1.0f) {
    const std::string etaName = prefix + "eta", kName = prefix + "k";
    bool hasR = params.has("reflectance");
    if (hasR && (params.has(etaName) || params.has(kName)))
        fail(params.where("reflectance", at),
             params.context() + ": give either \"reflectance\" or \"" + etaName + "\"/\"" + kName + "\", not both");
    if (hasR) {
        m.specular = reflectanceOrTexture(ctx, params, "reflectance", glm::vec3(0.0f), at, m.reflectanceTexture);
        if (m.reflectanceTexture >= 0) {  // the index from it per hit (shading.h trShadingMaterial)
            m.eta = glm::vec3(1.0f) / relativeTo;
            m.k = glm::vec3(0.0f);
            return;
        }
        // r < 1 here: k stays finite.
        const glm::vec3 r = glm::min(m.specular, glm::vec3(0.9999f));
        m.eta = glm::vec3(1.0f) / relativeTo;
        m.k = 2.0f * glm::sqrt(r) / glm::sqrt(glm::vec3(1.0f) - r) / relativeTo;
        return;
    }
    const bool etaGiven = params.has(etaName), kGiven = params.has(kName);
    const SourceLoc fitAt = etaGiven ? params.where(etaName, at) : kGiven ? params.where(kName, at) : at;
    // pbrt-v4's default conductor is copper, its measured spectra.
    const std::vector<double> cuEtaPairs = namedSpectrumPairs("metal-Cu-eta"), cuKPairs = namedSpectrumPairs("metal-Cu-k");
    std::vector<double> etaPairs = etaGiven ? std::vector<double>{} : cuEtaPairs;
    std::vector<double> kPairs = kGiven ? std::vector<double>{} : cuKPairs;
    const glm::vec3 cuEta = spectrumRgb(piecewiseLinear(cuEtaPairs), SpectrumRole::Index);
    const glm::vec3 cuK = spectrumRgb(piecewiseLinear(cuKPairs), SpectrumRole::Index);
    m.eta = colorParam(ctx, params, etaName, cuEta, at, SpectrumRole::Index, etaGiven ? &etaPairs : nullptr);
    m.k = colorParam(ctx, params, kName, cuK, at, SpectrumRole::Index, kGiven ? &kPairs : nullptr);
    // The Fresnel term squares and multiplies eta and k: within 1e-6 … 1e6
    // it stays in float's range (every real metal's is within 0.01 … 20).
    for (int c = 0; c < 3; ++c) {
        if (!(m.eta[c] >= 1e-6f && m.eta[c] <= 1e6f))
            fail(params.where(etaName, at), params.context() + ": " + etaName + " must be in 1e-6 … 1e6");
        if (!(m.k[c] >= 0.0f && m.k[c] <= 1e6f))
            fail(params.where(kName, at), params.context() + ": " + kName + " must be in 0 … 1e6");
    }
    m.specular = fresnelNormalIncidence(m.eta, m.k);
    // A spectrum beside a grey value (a float, an rgb of three equal values): the
    // grey one is flat. Beside an rgb colour, which has no spectrum, the spectrum
    // is taken at the channel wavelengths instead (recorded).
    auto flatIfGrey = [](std::vector<double>& pairs, const glm::vec3& v) {
        if (pairs.empty() && v.x == v.y && v.y == v.z) pairs = {360.0, double(v.x), 830.0, double(v.x)};
    };
    if (!etaPairs.empty() || !kPairs.empty()) {
        flatIfGrey(etaPairs, m.eta);
        flatIfGrey(kPairs, m.k);
        if (etaPairs.empty() || kPairs.empty()) {
            ctx.approximate(fitAt, params.context() + ": the " + etaName + "/" + kName +
                                       " spectrum taken at 630/532/465 nm beside an rgb colour (kdar renders in "
                                       "RGB; pbrt evaluates the Fresnel term per wavelength)");
        } else {
            const ConductorFit fit = fitConductorTables(etaPairs, kPairs, double(relativeTo));
            m.eta = fit.eta;
            m.k = fit.k;
            m.specular = fresnelNormalIncidence(fit.eta * relativeTo, fit.k * relativeTo);
            if (fit.maxError > 0.01)
                ctx.approximate(fitAt, fmt::format("{}: the {}/{} spectra fitted per channel to pbrt's film response "
                                                   "are off by up to {:.3f} in reflectance (a colour outside the sRGB "
                                                   "gamut is clamped into it)",
                                                   params.context(), etaName, kName, fit.maxError));
            return;
        }
    }
    m.eta /= relativeTo;
    m.k /= relativeTo;
}

// A dielectric's index (parameter `name`, pbrt's default 1.5): a float or a
// spectrum (pbrt's named glasses), within [lo, hi] at each channel's
// wavelength (630/532/465 nm): Fresnel and refraction divide by it and its
// square, which must stay normal floats (a coat's index also divides the
// conductor's, hence its narrower range). Returns the index at 532 nm and sets
// `perChannel` to the three, which the tracer disperses (shading.h: a path
// that meets an index that varies follows one channel from there on, as
// pbrt-v4 terminates its secondary wavelengths, for glass and coats alike).
struct IorRange {
    float lo, hi;
    const char* text;  // for messages
};
constexpr IorRange kIorRange{1e-6f, 1e6f, "1e-6 … 1e6"};
constexpr IorRange kCoatIorRange{1e-3f, 1e3f, "1e-3 … 1e3"};

float dielectricIor(Context& ctx, ParamList& params, const SourceLoc& at, const std::string& name,
                    const IorRange& range, glm::vec3& perChannel) {
    const SourceLoc eAt = params.where(name, at);
    const glm::vec3 eta = colorParam(ctx, params, name, glm::vec3(1.5f), at, SpectrumRole::Index);
    if (!(eta.x > 0.0f && eta.y > 0.0f && eta.z > 0.0f) || !std::isfinite(eta.x + eta.y + eta.z))
        fail(eAt, params.context() + ": " + name + " must be finite and > 0");
    for (int c = 0; c < 3; ++c)
        if (!(eta[c] >= range.lo && eta[c] <= range.hi))
            fail(eAt, params.context() + ": " + name + " must be in " + range.text);
    perChannel = eta;
    return eta.y;
}

// The slot of named material `name`: defined, or a placeholder that a later
// MakeNamedMaterial fills (pbrt-v4 allows forward references).
int namedMaterialSlot(Context& ctx, const std::string& name, const SourceLoc& at, const std::string& user) {
    auto it = ctx.namedMaterials.find(name);
    if (it != ctx.namedMaterials.end()) return it->second;
    auto pending = ctx.pendingMaterials.find(name);
    if (pending == ctx.pendingMaterials.end()) {
        Material placeholder;
        placeholder.name = name;
        ctx.scene.materials.push_back(placeholder);
        pending = ctx.pendingMaterials
                      .emplace(name, PendingMaterial{int(ctx.scene.materials.size()) - 1, at, user, ctx.includeChain()})
                      .first;
    }
    return pending->second.slot;
}

// pbrt-v4's MixMaterial: "string materials" [a b], "float amount" or a float
// texture (b's share).
void addMixMaterial(Context& ctx, ParamList& params, const SourceLoc& at, Material& m) {
    const SourceLoc mAt = params.where("materials", at);
    const std::vector<std::string> names = params.getStrings("materials");
    if (names.size() != 2)
        fail(mAt, params.context() + ": \"string materials\" must name exactly two materials");
    const SourceLoc aAt = params.where("amount", at);
    m.mixA = namedMaterialSlot(ctx, names[0], mAt, params.context());
    m.mixB = namedMaterialSlot(ctx, names[1], mAt, params.context());
    // A float texture: evaluated at each hit, clamped there as pbrt's MixMaterial
    // does (≤ 0 the first, ≥ 1 the second): no approximation.
    m.mixAmountTexture = textureParam(ctx, params, "amount", true);
    if (m.mixAmountTexture >= 0) return;
    float amount = params.getFloat("amount", 0.5f);
    if (!std::isfinite(amount)) fail(aAt, params.context() + ": 'amount' must be finite");
    if (amount < 0.0f || amount > 1.0f) {
        ctx.approximate(aAt, fmt::format("{}: amount {:g} clamped to [0, 1] (as pbrt does)", params.context(), amount));
        amount = std::clamp(amount, 0.0f, 1.0f);
    }
    m.mixAmount = amount;
}

// pbrt-v4's LayeredBxDF parameters of the coated materials: thickness
// (0.01), the walks' maxdepth (10) and nsamples (1), and the medium between
// the layers (albedo, g).
void layerParams(Context& ctx, ParamList& params, const SourceLoc& at, Material& m) {
    // A textured thickness is evaluated at each hit (hit_material.h; negative
    // values and NaN there are 0: no layer).
    m.thicknessTexture = textureParam(ctx, params, "thickness", true);
    if (m.thicknessTexture >= 0)
        if (const auto values = textureValues(ctx.scene.textures, m.thicknessTexture))
            for (float v : *values)
                if (!(v >= 0.0f)) {
                    ctx.approximate(params.where("thickness", at),
                                    params.context() + ": textured thickness: negative values are taken as 0");
                    break;
                }
    // (with a texture, pbrt's default stands in: a layer, so the host writes the medium; each hit writes its own)
    m.thickness = m.thicknessTexture >= 0 ? 0.01f : params.getFloat("thickness", 0.01f);
    if (!(m.thickness >= 0.0f) || !std::isfinite(m.thickness))
        fail(params.where("thickness", at), params.context() + ": 'thickness' must be finite and >= 0");
    const int depth = params.getInt("maxdepth", 10), samples = params.getInt("nsamples", 1);
    if (depth < 0 || depth > kMaxLayerDepth)
        fail(params.where("maxdepth", at),
             fmt::format("{}: 'maxdepth' must be in 0 … {} (kdar's limit)", params.context(), kMaxLayerDepth));
    if (samples < 1 || samples > kMaxLayerSamples)
        fail(params.where("nsamples", at),
             fmt::format("{}: 'nsamples' must be in 1 … {} (kdar's limit)", params.context(), kMaxLayerSamples));
    m.layerMaxDepth = depth;
    m.layerSamples = samples;
    // The medium between the layers (pbrt's "albedo", clamped to [0, 1] as pbrt
    // clamps it, and "g" of its Henyey–Greenstein phase function; layered.h).
    m.albedo = reflectanceParam(ctx, params, "albedo", glm::vec3(0.0f), at);
    const SourceLoc gAt = params.where("g", at);
    m.g = params.getFloat("g", 0.0f);
    if (!std::isfinite(m.g)) fail(gAt, params.context() + ": 'g' must be finite");
    if (std::fabs(m.g) > 0.99f) {  // pbrt's material clamps g to [−1, 1], its sampler to [−0.99, 0.99]
        ctx.approximate(gAt, fmt::format("{}: 'g' {:g} clamped to {:g} (as pbrt's phase function sampler clamps it)",
                                         params.context(), m.g, std::copysign(0.99f, m.g)));
        m.g = std::copysign(0.99f, m.g);
    }
}

}  // namespace

int addMaterial(Context& ctx, const std::string& type, ParamList& params, const SourceLoc& at,
                const std::string& name) {
    Material m;
    m.name = name;
    m.definedAt = at.str();
    if (type == "diffuse") {
        m.kind = MaterialKind::Diffuse;
        m.reflectance = reflectanceOrTexture(ctx, params, "reflectance", glm::vec3(0.5f), at, m.reflectanceTexture);
    } else if (type == "conductor") {
        m.kind = MaterialKind::Conductor;
        m.reflectance = glm::vec3(0.0f);
        conductorIndex(ctx, params, at, m, "");
        m.roughness =
            roughnessParam(ctx, params, at, &m.smooth, "", &m.roughnessTexture, &m.vRoughness, &m.vRoughnessTexture);
    } else if (type == "coateddiffuse") {
        m.kind = MaterialKind::CoatedDiffuse;
        m.reflectance = reflectanceOrTexture(ctx, params, "reflectance", glm::vec3(0.5f), at, m.reflectanceTexture);
        m.ior = dielectricIor(ctx, params, at, "eta", kCoatIorRange, m.iorRgb);
        m.specular = fresnelNormalIncidence(m.iorRgb, glm::vec3(0.0f));
        layerParams(ctx, params, at, m);
        // An index-matched coat (eta 1) reflects nothing at any angle and passes
        // everything: the base alone, a diffuse material (its roughness moot;
        // pbrt's walk then only loses the layer's transmittance, which kdar
        // keeps: so only a coat of thickness 0 is exactly the base).
        if (m.iorRgb == glm::vec3(1.0f) && m.thickness == 0.0f) {
            m.kind = MaterialKind::Diffuse;
            params.consume("roughness");
            params.consume("uroughness");
            params.consume("vroughness");
            params.consume("remaproughness");
        } else {
            m.roughness = roughnessParam(ctx, params, at, &m.smooth, "", &m.roughnessTexture);
            if (m.iorRgb == glm::vec3(1.0f)) m.smooth = true, m.roughnessTexture = -1;
        }
    } else if (type == "dielectric") {
        m.kind = MaterialKind::Dielectric;
        m.reflectance = glm::vec3(0.0f);
        m.ior = dielectricIor(ctx, params, at, "eta", kIorRange, m.iorRgb);
        m.roughness =
            roughnessParam(ctx, params, at, &m.smooth, "", &m.roughnessTexture, &m.vRoughness, &m.vRoughnessTexture);
        // An index-matched interface only passes light on (pbrt: specular at eta 1).
        if (m.iorRgb == glm::vec3(1.0f)) m.smooth = true, m.roughnessTexture = -1, m.vRoughnessTexture = -1;
        m.specular = fresnelNormalIncidence(m.iorRgb, glm::vec3(0.0f));
    } else if (type == "coatedconductor") {
        // pbrt-v4's CoatedConductorMaterial: the conductor's index is relative
        // to the coat's (eta and k divided by interface.eta).
        m.kind = MaterialKind::CoatedConductor;
        m.reflectance = glm::vec3(0.0f);
        m.ior = dielectricIor(ctx, params, at, "interface.eta", kCoatIorRange, m.iorRgb);
        conductorIndex(ctx, params, at, m, "conductor.", m.ior);
        // A dispersive coat: each channel's conductor index relative to that
        // channel's coat index (pbrt-v4 divides the spectra wavelength by wavelength).
        if (m.iorRgb != glm::vec3(m.ior) && m.reflectanceTexture < 0) {
            m.eta = m.eta * m.ior / m.iorRgb;
            m.k = m.k * m.ior / m.iorRgb;
        }
        m.roughness = roughnessParam(ctx, params, at, &m.smooth, "interface.", &m.roughnessTexture);
        if (m.iorRgb == glm::vec3(1.0f)) m.smooth = true, m.roughnessTexture = -1;
        m.baseRoughness = roughnessParam(ctx, params, at, &m.baseSmooth, "conductor.", &m.baseRoughnessTexture);
        layerParams(ctx, params, at, m);
    } else if (type == "thindielectric") {
        m.kind = MaterialKind::ThinDielectric;
        m.reflectance = glm::vec3(0.0f);
        m.ior = dielectricIor(ctx, params, at, "eta", kIorRange, m.iorRgb);
        m.smooth = true;
    } else if (type == "diffusetransmission") {
        m.kind = MaterialKind::DiffuseTransmission;
        const float scale = params.getFloat("scale", 1.0f);
        if (!(scale >= 0.0f) || !std::isfinite(scale))
            fail(params.where("scale", at), params.context() + ": 'scale' must be finite and >= 0");
        m.reflectance =
            reflectanceOrTexture(ctx, params, "reflectance", glm::vec3(0.25f), at, m.reflectanceTexture, scale);
        m.transmittance =
            reflectanceOrTexture(ctx, params, "transmittance", glm::vec3(0.25f), at, m.transmittanceTexture, scale);
    } else if (type == "mix") {
        m.kind = MaterialKind::Mix;
        addMixMaterial(ctx, params, at, m);
    } else {
        fail(at, "unsupported material type \"" + type +
                     "\" (kdar supports diffuse, conductor, coateddiffuse, coatedconductor, dielectric, thindielectric, "
                     "diffusetransmission, mix)");
    }
    // pbrt-v4's "displacement" (a float texture or value, every material but a
    // mix): bump mapping of the shading normal (shading.h trPerturbedNormal).
    if (m.kind != MaterialKind::Mix && params.has("displacement"))
        m.displacementTexture = textureOperand(ctx, params, "displacement", true, 0.0f, at);
    // pbrt-v4's "normalmap": the shading normal from an image. pbrt reads one
    // given to a mix too (an unreadable file is an error), whose MixMaterial
    // does not use it: so does kdar (the tracer shades a mix's members).
    m.normalMapTexture = normalMapTexture(ctx, params, at);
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
    ctx.gs.material = namedMaterialSlot(ctx, name, at, "NamedMaterial");
}

void checkNamedMaterialsDefined(const Context& ctx) {
    // A name never defined is an error where something would shade with it: a
    // shape, or a mix (pbrt-v4 looks names up when it makes a shape's
    // material; a NamedMaterial no shape follows is not an error there).
    auto used = [&ctx](int slot) {
        for (const Shape& shape : ctx.scene.shapes)
            if (shape.material == slot) return true;
        for (const Material& m : ctx.scene.materials)
            if (m.kind == MaterialKind::Mix && (m.mixA == slot || m.mixB == slot)) return true;
        return false;
    };
    // The earliest use in the file order is reported (std::map orders by name).
    const PendingMaterial* first = nullptr;
    std::string firstName;
    for (const auto& [name, p] : ctx.pendingMaterials)
        if ((!first || p.slot < first->slot) && used(p.slot)) first = &p, firstName = name;
    if (!first) return;
    std::vector<std::string> known;
    for (const auto& [name, index] : ctx.namedMaterials) known.push_back(name);
    throw Error(first->at.str() + ": " + first->user + ": unknown material \"" + firstName +
                "\" (no MakeNamedMaterial defines it in the scene)" + didYouMean(firstName, known) +
                first->includeChain);
}

namespace {

std::string materialLabel(const Material& m) { return m.name.empty() ? "(unnamed)" : "\"" + m.name + "\""; }

// How many mix materials deep m nests (0: not a mix); throws on a cycle.
int mixDepth(const std::vector<Material>& materials, int m, std::vector<int>& state) {
    const Material& mat = materials[size_t(m)];
    if (mat.kind != MaterialKind::Mix) return 0;
    if (state[size_t(m)] == 1)
        throw Error(mat.definedAt + ": mix material " + materialLabel(mat) + " contains itself (a cycle of mix materials)");
    if (state[size_t(m)] >= 2) return state[size_t(m)] - 2;
    state[size_t(m)] = 1;
    const int d = 1 + std::max(mixDepth(materials, mat.mixA, state), mixDepth(materials, mat.mixB, state));
    state[size_t(m)] = 2 + d;
    return d;
}

}  // namespace

void checkMixMaterials(const Context& ctx) {
    const std::vector<Material>& materials = ctx.scene.materials;
    std::vector<int> state(materials.size(), 0);  // 0 unseen, 1 on the path, 2 + depth done
    for (size_t m = 0; m < materials.size(); ++m) {
        const int depth = mixDepth(materials, int(m), state);
        if (depth > kMaxMixDepth)
            throw Error(fmt::format("{}: mix material {} nests {} mix materials; kdar resolves at most {}",
                                    materials[m].definedAt, materialLabel(materials[m]), depth, kMaxMixDepth));
    }
}

}  // namespace kdar::pbrt
