// pbrt_textures.cpp — the Texture directive (pbrt-v4's imagemap, checkerboard,
// scale, mix, constant) and "texture" material parameters, reduced to
// Scene::textures. Images are only named here: tracer/texture_images.cpp reads
// them when the scene is flattened (and `kdar info` checks them), as it does
// for environment maps, so the parser (and its fuzzers) needs no image library.
#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scene/pbrt_context.h"
#include "scene/suggest.h"

namespace kdar::pbrt {

namespace {

std::map<std::string, int>& texturesOf(Context& ctx, bool isFloat) {
    return isFloat ? ctx.floatTextures : ctx.spectrumTextures;
}

// Why a reference to texture `ref` finds none: "no float texture named "x""
// and either the other kind's texture of that name or `hint` and a suggestion.
std::string noSuchTexture(Context& ctx, const std::string& ref, bool isFloat, const char* hint) {
    std::vector<std::string> names;
    for (const auto& [n, i] : texturesOf(ctx, isFloat)) names.push_back(n);
    const bool otherKind = texturesOf(ctx, !isFloat).count(ref) > 0;
    return std::string("no ") + (isFloat ? "float" : "spectrum") + " texture named \"" + ref + "\"" +
           (otherKind ? std::string(" (there is a ") + (isFloat ? "spectrum" : "float") + " texture of that name)"
                      : std::string(" (") + hint + ")" + didYouMean(ref, names));
}

int addConstant(Context& ctx, const glm::vec3& value, bool isFloat) {
    Texture t;
    t.kind = TextureKind::Constant;
    t.value = value;
    t.isFloat = isFloat;
    ctx.scene.textures.push_back(t);
    return int(ctx.scene.textures.size()) - 1;
}

// Texture space from world space: the inverse of the CTM at the Texture
// directive (pbrt-v4 keeps the CTM at the shutter's open for textures).
glm::mat4 textureSpace(const Context& ctx, const SourceLoc& at, const std::string& context) {
    const glm::mat4& m = ctx.gs.ctm[0];
    const float det = glm::determinant(glm::mat3(m));
    if (!std::isfinite(det) || std::fabs(det) < 1.0e-30f)
        fail(at, context + ": the current transformation is singular, so the texture has no texture space");
    return glm::inverse(m);
}

// pbrt-v4's 2D texture mappings (TextureMapping2D::Create): "uv" (s, t) =
// (uscale·u + udelta, vscale·v + vdelta); "spherical", "cylindrical" and
// "planar" (udelta + q·v1, vdelta + q·v2) of the point q in texture space.
void textureMapping(Context& ctx, ParamList& params, const SourceLoc& at, Texture& t) {
    const SourceLoc mAt = params.where("mapping", at);
    const std::string mapping = params.getString("mapping", "uv");
    if (mapping == "uv") t.mapping = TextureMapping::UV;
    else if (mapping == "spherical") t.mapping = TextureMapping::Spherical;
    else if (mapping == "cylindrical") t.mapping = TextureMapping::Cylindrical;
    else if (mapping == "planar") t.mapping = TextureMapping::Planar;
    else
        fail(mAt, params.context() + ": unknown mapping \"" + mapping +
                      "\" (pbrt's are uv, spherical, cylindrical, planar)" +
                      didYouMean(mapping, {"uv", "spherical", "cylindrical", "planar"}));
    if (t.mapping != TextureMapping::UV) {
        t.textureFromWorld = textureSpace(ctx, at, params.context());
        // pbrt reads no scale for these mappings (it warns of the parameter as unused).
        for (const char* unused : {"uscale", "vscale"})
            if (const Param* p = params.consume(unused))
                ctx.approximate(p->loc, params.context() + ": '" + unused + "' is not used by the " + mapping +
                                            " mapping (as in pbrt-v4)");
    }
    if (t.mapping == TextureMapping::Planar) {
        t.v1 = params.getVector("v1").value_or(glm::vec3(1.0f, 0.0f, 0.0f));
        t.v2 = params.getVector("v2").value_or(glm::vec3(0.0f, 1.0f, 0.0f));
    }
    if (t.mapping == TextureMapping::UV) {
        t.su = params.getFloat("uscale", 1.0f);
        t.sv = params.getFloat("vscale", 1.0f);
    }
    if (t.mapping == TextureMapping::UV || t.mapping == TextureMapping::Planar) {
        t.du = params.getFloat("udelta", 0.0f);
        t.dv = params.getFloat("vdelta", 0.0f);
    }
    for (float v : {t.su, t.sv, t.du, t.dv})
        if (!std::isfinite(v)) fail(at, params.context() + ": uscale, vscale, udelta and vdelta must be finite");
}

// fbm and wrinkled's parameters (pbrt-v4: "integer octaves" 8, "float roughness" 0.5).
void noiseParameters(ParamList& params, const SourceLoc& at, Texture& t) {
    t.octaves = params.getInt("octaves", 8);
    if (t.octaves < 0 || t.octaves > kMaxNoiseOctaves)
        fail(params.where("octaves", at), params.context() + fmt::format(": 'octaves' must lie in 0 ... {} (given {})",
                                                                         kMaxNoiseOctaves, t.octaves));
    t.omega = params.getFloat("roughness", 0.5f);
    if (!std::isfinite(t.omega))
        fail(params.where("roughness", at), params.context() + ": 'roughness' must be finite");
}

void imageMap(Context& ctx, ParamList& params, const SourceLoc& at, Texture& t) {
    t.kind = TextureKind::Image;
    const SourceLoc fAt = params.where("filename", at);
    if (!params.has("filename")) fail(at, params.context() + ": an imagemap needs a \"string filename\"");
    const std::string file = params.getString("filename", "");
    t.filename = ctx.resolve(file, fAt, params.context() + " filename");
    ctx.scene.inputFiles.push_back(t.filename);
    const std::string wrap = params.getString("wrap", "repeat");
    if (wrap == "repeat") t.wrap = TextureWrap::Repeat;
    else if (wrap == "black") t.wrap = TextureWrap::Black;
    else if (wrap == "clamp") t.wrap = TextureWrap::Clamp;
    else
        fail(params.where("wrap", at), params.context() + ": unknown wrap mode \"" + wrap +
                                           "\" (pbrt's are repeat, black, clamp)" +
                                           didYouMean(wrap, {"repeat", "black", "clamp"}));
    t.scale = params.getFloat("scale", 1.0f);
    if (!std::isfinite(t.scale)) fail(params.where("scale", at), params.context() + ": 'scale' must be finite");
    t.invert = params.getBool("invert", false);
    if (params.has("encoding")) {
        const SourceLoc eAt = params.where("encoding", at);
        const std::string e = params.getString("encoding", "");
        if (e == "linear") t.encoding = Texture::Encoding::Linear;
        else if (e == "sRGB") t.encoding = Texture::Encoding::SRGB;
        else if (e.rfind("gamma ", 0) == 0) {
            t.encoding = Texture::Encoding::Gamma;
            char* end = nullptr;
            const double g = std::strtod(e.c_str() + 6, &end);
            if (!end || *end != '\0' || !(g > 0.0 && g < 100.0))
                fail(eAt, params.context() + ": encoding \"" + e + "\": the gamma must be a number in (0, 100)");
            t.gamma = float(g);
        } else {
            fail(eAt, params.context() + ": unknown encoding \"" + e + "\" (pbrt's are \"linear\", \"sRGB\", "
                                         "\"gamma <value>\")");
        }
    }
    const std::string filter = params.getString("filter", "bilinear");
    if (filter != "bilinear")
        ctx.approximate(params.where("filter", at),
                        params.context() + ": filter \"" + filter +
                            "\" replaced by bilinear lookups (kdar has no ray differentials: the pixel's samples "
                            "integrate the texture)");
    if (const Param* p = params.consume("maxanisotropy"))
        ctx.approximate(p->loc, params.context() + ": 'maxanisotropy' ignored (no EWA filtering)");
    textureMapping(ctx, params, at, t);
}

// Ops of the texture program of t (texture.h evaluates at most kMaxTextureOps).
int programSize(const std::vector<Texture>& textures, int t) {
    const Texture& x = textures[size_t(t)];
    int n = 1;
    for (int c : {x.a, x.b, x.amount})
        if (c >= 0) n += programSize(textures, c);
    return n;
}

}  // namespace

int textureOperand(Context& ctx, ParamList& params, const std::string& name, bool isFloat, float fallback,
                   const SourceLoc& at) {
    const int t = textureParam(ctx, params, name, isFloat);
    if (t >= 0) return t;
    if (isFloat) return addConstant(ctx, glm::vec3(params.getFloat(name, fallback)), true);
    return addConstant(ctx, colorParam(ctx, params, name, glm::vec3(fallback), at), false);
}

int derivedFloatTexture(Context& ctx, TextureKind kind, int a, int b, int amount) {
    Texture t;
    t.kind = kind;
    t.a = a;
    t.b = b;
    t.amount = amount;
    t.isFloat = true;
    t.name = ctx.scene.textures[size_t(a)].name;
    t.where = ctx.scene.textures[size_t(a)].where;
    ctx.scene.textures.push_back(t);
    return int(ctx.scene.textures.size()) - 1;
}

int floatConstantTexture(Context& ctx, float value) { return addConstant(ctx, glm::vec3(value), true); }

int normalMapTexture(Context& ctx, ParamList& params, const SourceLoc& at) {
    if (!params.has("normalmap")) return -1;
    const SourceLoc fAt = params.where("normalmap", at);
    const std::string file = params.getString("normalmap", "");
    if (file.empty()) return -1;  // pbrt-v4: no normal map
    Texture t;
    t.kind = TextureKind::Image;
    t.filename = ctx.resolve(file, fAt, params.context() + " normalmap");
    ctx.scene.inputFiles.push_back(t.filename);
    // pbrt-v4's BasicScene::startLoadingNormalMaps: Image::Read(…, ColorEncoding::Linear),
    // looked up by Bilerp with WrapMode::Repeat, no scale, no clamp.
    t.encoding = Texture::Encoding::Linear;
    t.wrap = TextureWrap::Repeat;
    t.normalMap = true;
    t.name = "normalmap";
    t.where = fAt.str();
    ctx.scene.textures.push_back(t);
    return int(ctx.scene.textures.size()) - 1;
}

std::optional<std::vector<float>> textureValues(const std::vector<Texture>& textures, int t) {
    constexpr size_t kMost = 64;
    const Texture& x = textures[size_t(t)];
    if (x.kind == TextureKind::Constant) return std::vector<float>{x.value.x};
    // Only combinations of values have values the parser can list (images,
    // noise, directionmix and pending references do not).
    const bool combines = x.kind == TextureKind::Checkerboard || x.kind == TextureKind::Dots ||
                          x.kind == TextureKind::Scale || x.kind == TextureKind::Mix || x.kind == TextureKind::Sqrt;
    if (!combines) return std::nullopt;
    const auto a = textureValues(textures, x.a);
    if (!a) return std::nullopt;
    std::vector<float> out;
    auto add = [&out](float v) {
        if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
    };
    if (x.kind == TextureKind::Sqrt) {
        for (float v : *a) add(v > 0.0f ? std::sqrt(v) : 0.0f);  // texture.h's TR_TEX_SQRT
        return out;
    }
    const auto b = textureValues(textures, x.b);
    if (!b) return std::nullopt;
    if (x.kind == TextureKind::Checkerboard || x.kind == TextureKind::Dots) {
        for (float v : *a) add(v);
        for (float v : *b) add(v);
    } else if (x.kind == TextureKind::Scale) {
        for (float u : *a)
            for (float v : *b) add(u * v);
    } else {  // Mix: a·(1 − m) + b·m, texture.h's order
        const auto m = textureValues(textures, x.amount);
        if (!m) return std::nullopt;
        for (float u : *a)
            for (float v : *b)
                for (float w : *m) add(u * (1.0f - w) + v * w);
    }
    if (out.size() > kMost) return std::nullopt;
    return out;
}

void addTexture(Context& ctx, const std::string& name, const std::string& type, const std::string& cls,
                ParamList& params, const SourceLoc& at) {
    ctx.definingTexture = true;
    struct Done {
        Context& ctx;
        ~Done() { ctx.definingTexture = false; }
    } done{ctx};
    bool isFloat = false;
    if (type == "float") isFloat = true;
    else if (type != "spectrum" && type != "color" && type != "rgb")
        fail(at, "Texture \"" + name + "\": unknown texture type \"" + type + "\" (pbrt's are \"spectrum\" and "
                 "\"float\")");
    Texture t;
    t.name = name;
    t.where = at.str();
    t.isFloat = isFloat;
    if (cls == "constant") {
        t.kind = TextureKind::Constant;
        t.value = isFloat ? glm::vec3(params.getFloat("value", 1.0f)) : colorParam(ctx, params, "value", glm::vec3(1.0f), at);
    } else if (cls == "imagemap") {
        imageMap(ctx, params, at, t);
    } else if (cls == "checkerboard") {
        t.kind = TextureKind::Checkerboard;
        const int dimension = params.getInt("dimension", 2);
        if (dimension != 2 && dimension != 3)
            fail(params.where("dimension", at),
                 params.context() + fmt::format(": 'dimension' must be 2 or 3 (given {})", dimension));
        t.a = textureOperand(ctx, params, "tex1", isFloat, 1.0f, at);
        t.b = textureOperand(ctx, params, "tex2", isFloat, 0.0f, at);
        if (dimension == 3) {
            t.mapping = TextureMapping::Point3D;
            t.textureFromWorld = textureSpace(ctx, at, params.context());
        } else {
            textureMapping(ctx, params, at, t);
        }
    } else if (cls == "scale") {
        t.kind = TextureKind::Scale;
        t.a = textureOperand(ctx, params, "tex", isFloat, 1.0f, at);
        t.b = textureOperand(ctx, params, "scale", true, 1.0f, at);
    } else if (cls == "mix") {
        t.kind = TextureKind::Mix;
        t.a = textureOperand(ctx, params, "tex1", isFloat, 0.0f, at);
        t.b = textureOperand(ctx, params, "tex2", isFloat, 1.0f, at);
        t.amount = textureOperand(ctx, params, "amount", true, 0.5f, at);
    } else if (cls == "directionmix") {
        t.kind = TextureKind::DirectionMix;
        t.a = textureOperand(ctx, params, "tex1", isFloat, 0.0f, at);
        t.b = textureOperand(ctx, params, "tex2", isFloat, 1.0f, at);
        const SourceLoc dAt = params.where("dir", at);
        const glm::vec3 dir = params.getVector("dir").value_or(glm::vec3(0.0f, 1.0f, 0.0f));
        // pbrt-v4: Normalize(renderFromTexture(dir)), the CTM's linear part.
        const glm::vec3 world = glm::mat3(ctx.gs.ctm[0]) * dir;
        const float len = glm::length(world);
        if (!(len > 1.0e-30f) || !std::isfinite(len))
            fail(dAt, params.context() + ": 'dir' (in world space) must be a nonzero finite direction");
        t.direction = world / len;
    } else if (cls == "dots") {
        t.kind = TextureKind::Dots;
        t.a = textureOperand(ctx, params, "outside", isFloat, 0.0f, at);
        t.b = textureOperand(ctx, params, "inside", isFloat, 1.0f, at);
        textureMapping(ctx, params, at, t);
    } else if (isFloat && (cls == "fbm" || cls == "wrinkled" || cls == "windy")) {
        t.kind = cls == "fbm" ? TextureKind::FBm : cls == "wrinkled" ? TextureKind::Wrinkled : TextureKind::Windy;
        if (cls != "windy") noiseParameters(params, at, t);
        t.textureFromWorld = textureSpace(ctx, at, params.context());
    } else if (!isFloat && cls == "marble") {
        t.kind = TextureKind::Marble;
        noiseParameters(params, at, t);
        t.marbleScale = params.getFloat("scale", 1.0f);
        t.variation = params.getFloat("variation", 0.2f);
        if (!std::isfinite(t.marbleScale) || !std::isfinite(t.variation))
            fail(at, params.context() + ": 'scale' and 'variation' must be finite");
        t.textureFromWorld = textureSpace(ctx, at, params.context());
    } else if (isFloat && cls == "marble") {
        fail(at, "Texture \"" + name + "\": \"marble\" is a spectrum texture in pbrt-v4 (declare it \"spectrum\")");
    } else if (!isFloat && (cls == "fbm" || cls == "wrinkled" || cls == "windy")) {
        fail(at, "Texture \"" + name + "\": \"" + cls + "\" is a float texture in pbrt-v4 (declare it \"float\")");
    } else {
        static const std::vector<std::string> kClasses = {"imagemap", "checkerboard", "scale", "mix",    "constant",
                                                          "directionmix", "dots", "fbm", "wrinkled", "windy", "marble"};
        const bool known = cls == "bilerp" || cls == "ptex";
        fail(at, "Texture \"" + name + "\": " + (known ? "unsupported" : "unknown") + " texture class \"" + cls +
                     "\" (kdar supports imagemap, checkerboard, scale, mix, constant, directionmix, dots, fbm, "
                     "wrinkled, windy, marble)" +
                     (known ? std::string() : didYouMean(cls, kClasses)));
    }
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(t.value[c])) fail(at, "Texture \"" + name + "\": the value must be finite");
    params.finish();
    // pbrt-v4 refuses to redefine a texture name (of the same kind).
    if (texturesOf(ctx, isFloat).count(name))
        fail(at, "Texture \"" + name + "\": a " + std::string(isFloat ? "float" : "spectrum") +
                     " texture of this name is already defined");
    ctx.scene.textures.push_back(std::move(t));
    texturesOf(ctx, isFloat)[name] = int(ctx.scene.textures.size()) - 1;
}

int textureParam(Context& ctx, ParamList& params, const std::string& name, bool isFloat) {
    const Param* p = params.findConst(name);
    if (!p || p->type != "texture") return -1;
    params.consume(name);
    if (p->strings.size() != 1)
        fail(p->loc, params.context() + ": parameter '" + name + "' names " + std::to_string(p->strings.size()) +
                         " textures, not one");
    const std::string& ref = p->strings[0];
    const std::map<std::string, int>& known = texturesOf(ctx, isFloat);
    auto it = known.find(ref);
    if (it == known.end() && !ctx.definingTexture) {
        // A material or shape may name a texture defined later (pbrt-v4 makes
        // every texture first): a placeholder, filled when parsing ends.
        Texture t;
        t.kind = TextureKind::Pending;
        t.isFloat = isFloat;
        t.name = ref;
        t.where = p->loc.str();
        ctx.scene.textures.push_back(t);
        const int slot = int(ctx.scene.textures.size()) - 1;
        ctx.pendingTextures.push_back(PendingTexture{slot, ref, isFloat, p->loc, params.context(), ctx.includeChain()});
        return slot;
    }
    if (it == known.end())
        fail(p->loc, params.context() + ": parameter '" + name + "': " +
                         noSuchTexture(ctx, ref, isFloat, "a Texture directive must define it first"));
    checkTextureSize(ctx, it->second, p->loc, params.context());
    return it->second;
}

int scaledTexture(Context& ctx, int texture, float scale) {
    Texture product;
    product.kind = TextureKind::Scale;
    product.a = texture;
    product.b = addConstant(ctx, glm::vec3(scale), true);
    product.name = ctx.scene.textures[size_t(texture)].name;
    ctx.scene.textures.push_back(product);
    return int(ctx.scene.textures.size()) - 1;
}

const Texture* textureNeedingPoint(const std::vector<Texture>& textures, int t) {
    const Texture& x = textures[size_t(t)];
    const bool own = x.mapping != TextureMapping::UV || x.kind == TextureKind::FBm ||
                     x.kind == TextureKind::Wrinkled || x.kind == TextureKind::Windy ||
                     x.kind == TextureKind::Marble || x.kind == TextureKind::DirectionMix;
    if (own) return &x;
    for (int c : {x.a, x.b, x.amount})
        if (c >= 0)
            if (const Texture* y = textureNeedingPoint(textures, c)) return y;
    return nullptr;
}

void resolvePendingTextures(Context& ctx) {
    for (const PendingTexture& p : ctx.pendingTextures) {
        const std::map<std::string, int>& known = texturesOf(ctx, p.isFloat);
        auto it = known.find(p.name);
        if (it == known.end())
            throw Error(p.at.str() + ": " + p.context + ": " +
                        noSuchTexture(ctx, p.name, p.isFloat, "no Texture directive defines it in the scene") +
                        p.includeChain);
        ctx.scene.textures[size_t(p.slot)] = ctx.scene.textures[size_t(it->second)];
        checkTextureSize(ctx, p.slot, p.at, p.context);
    }
    if (ctx.pendingTextures.empty()) return;
    for (const Shape& s : ctx.scene.shapes) {
        const std::string problem = s.alphaTexture >= 0 ? alphaTextureProblem(ctx.scene.textures, s.alphaTexture) : "";
        if (!problem.empty()) throw Error(s.where + ": Shape: " + problem);
    }
    ctx.pendingTextures.clear();
}

std::string alphaTextureProblem(const std::vector<Texture>& textures, int alpha) {
    const Texture* x = textureNeedingPoint(textures, alpha);
    if (!x) return "";
    return "its alpha texture \"" + x->name + "\" (" + x->where +
           ") depends on the point or the normal (a spherical, cylindrical or planar mapping, a 3D texture or "
           "directionmix); kdar's alpha masks take uv-mapped textures";
}

void checkTextureSize(const Context& ctx, int texture, const SourceLoc& at, const std::string& context) {
    const int size = programSize(ctx.scene.textures, texture);
    if (size > kMaxTextureOps)
        fail(at, fmt::format("{}: texture \"{}\" has {} parts (textures and values); kdar evaluates at most {}",
                             context, ctx.scene.textures[size_t(texture)].name, size, kMaxTextureOps));
}

}  // namespace kdar::pbrt
