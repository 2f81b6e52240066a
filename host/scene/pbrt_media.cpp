// pbrt_media.cpp — MakeNamedMedium and MediumInterface. kdar has no
// participating media (no volumetric transport). A medium that is only ever
// the inside of dielectric shapes (coloured glass, a liquid in a glass: the
// public collection's kroken and watercolor) is ignored and recorded: the
// dielectric renders clear. Any other use — a medium outside a shape, inside
// a shape of another material (pbrt's "interface" boundaries of clouds and
// smoke), around the camera or a light — is an error naming the medium, as an
// image without the medium would be a different picture rather than an
// approximation of it.
#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scene/pbrt_context.h"
#include "scene/suggest.h"

namespace kdar::pbrt {

namespace {

const std::vector<std::string> kMediumTypes = {"homogeneous", "uniformgrid", "rgbgrid", "cloud", "nanovdb"};

std::string definedAt(const Context& ctx, const std::string& name) {
    auto it = ctx.media.find(name);
    return it == ctx.media.end() ? "" : " (" + it->second.type + ", " + it->second.at.str() + ")";
}

}  // namespace

void defineMedium(Context& ctx, const std::string& name, ParamList& params, const SourceLoc& at) {
    if (ctx.media.count(name)) fail(at, "MakeNamedMedium: \"" + name + "\" is already defined, at " + ctx.media[name].at.str());
    if (!params.has("type")) fail(at, "MakeNamedMedium \"" + name + "\" needs a \"string type\" parameter");
    const std::string type = params.getString("type", "");
    if (std::find(kMediumTypes.begin(), kMediumTypes.end(), type) == kMediumTypes.end())
        fail(params.where("type", at), "MakeNamedMedium \"" + name + "\": unknown medium type \"" + type +
                                           "\" (pbrt-v4's are homogeneous, uniformgrid, rgbgrid, cloud, nanovdb)" +
                                           didYouMean(type, kMediumTypes));
    // The medium's other parameters are not read: kdar renders no medium.
    ctx.media[name] = NamedMedium{at, type};
}

void noteMediumUse(Context& ctx, MediumUse::Who who, const SourceLoc& at) {
    if (ctx.gs.insideMedium.empty() && ctx.gs.outsideMedium.empty()) return;
    ctx.mediumUses.push_back(MediumUse{who, ctx.gs.insideMedium, ctx.gs.outsideMedium, ctx.gs.material, at});
}

void checkMedia(Context& ctx) {
    std::vector<std::string> names;
    for (const auto& [n, m] : ctx.media) names.push_back(n);
    std::set<std::string> recorded;
    for (const MediumUse& u : ctx.mediumUses) {
        for (const std::string* n : {&u.inside, &u.outside})
            if (!n->empty() && !ctx.media.count(*n))
                fail(u.at, "no medium named \"" + *n + "\" (MakeNamedMedium defines media)" + didYouMean(*n, names));
        const char* what = u.who == MediumUse::Who::Camera ? "the camera" : u.who == MediumUse::Who::Light ? "a light" : "";
        const std::string medium = !u.outside.empty() ? u.outside : u.inside;
        const std::string refused = fmt::format(
            "kdar has no participating media, and the medium \"{}\"{} is {}: without it the image would not be "
            "the scene's (only a medium inside dielectric shapes is ignored, their glass rendered clear)",
            medium, definedAt(ctx, medium),
            *what ? std::string(what) + "'s (MediumInterface's outside)"
                  : !u.outside.empty() ? "outside this shape (also where that is inside another glass: kdar does "
                                         "not nest media)"
                                       : "inside a shape that is not a dielectric");
        if (u.who != MediumUse::Who::Shape) {
            if (!u.outside.empty()) fail(u.at, refused);
            continue;  // a camera or light "inside" a medium is no medium for them (pbrt reads the outside)
        }
        const MaterialKind kind = ctx.scene.materials[size_t(u.material)].kind;
        const bool dielectric = kind == MaterialKind::Dielectric || kind == MaterialKind::ThinDielectric;
        if (!u.outside.empty() || !dielectric) fail(u.at, refused);
        if (recorded.insert(u.inside).second)
            ctx.approximate(u.at, fmt::format("the medium \"{}\"{} inside dielectric shapes is ignored (kdar has no "
                                              "participating media): the dielectric renders clear, without its "
                                              "absorption or scattering",
                                              u.inside, definedAt(ctx, u.inside)));
    }
}

}  // namespace kdar::pbrt
