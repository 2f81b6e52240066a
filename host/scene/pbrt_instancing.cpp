// pbrt_instancing.cpp — pbrt-v4's object instancing (ObjectBegin / ObjectEnd /
// ObjectInstance), flattened: each instance is a copy of the definition's
// shapes, placed by the instance's CTM times the CTM of their definition
// (pbrt's renderFromInstance · renderFromObject), its motion included. kdar
// has no instanced acceleration structure, so the copies count against
// kMaxInstancedTriangles and kMaxInstancedShapes. ObjectBegin is an
// AttributeBegin, ObjectEnd its AttributeEnd, as in pbrt-v4; an instance may
// come before its definition (pbrt resolves them after the scene).
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/glm.hpp>

#include "kdar/error.h"
#include "scene/pbrt_context.h"
#include "scene/suggest.h"
#include "scene/transform.h"

namespace kdar::pbrt {

namespace {

constexpr std::uint64_t kMaxInstancedTriangles = 20000000;
constexpr std::uint64_t kMaxInstancedShapes = 1000000;

// Copies object `name`'s shapes into the scene, placed by `inst`. A moving
// instance of a static definition's mesh carries the definition's transform
// in its vertices, so that only the instance's own motion is interpolated, as
// pbrt's AnimatedPrimitive over the definition; a quadric cannot, and a moving
// definition under a transformed instance is interpolated as one product
// (both recorded).
void instantiate(Context& ctx, const std::string& name, const AnimatedTransform& inst, const SourceLoc& at) {
    const auto it = ctx.objects.find(name);
    if (it == ctx.objects.end()) {
        std::vector<std::string> known;
        for (const auto& [n, def] : ctx.objects) known.push_back(n);
        fail(at, "ObjectInstance \"" + name + "\": no ObjectBegin in the scene defines it" + didYouMean(name, known));
    }
    const bool instMoves = inst.start != inst.end;
    const bool instIdentity = !instMoves && inst.start == glm::mat4(1.0f);
    bool productNoted = false;
    auto refuseBeyond = [&](std::uint64_t count, std::uint64_t most, const char* what) {
        if (count > most)
            fail(at, fmt::format("ObjectInstance \"{}\": the instances so far copy {} {}, more than the {} kdar "
                                 "copies (it flattens instances; it has no instanced acceleration structure)",
                                 name, count, what, most));
    };
    for (const Shape& def : it->second.shapes) {
        ctx.instancedTriangles += def.mesh.triangles.size();
        ++ctx.instancedShapes;
        refuseBeyond(ctx.instancedTriangles, kMaxInstancedTriangles, "triangles");
        refuseBeyond(ctx.instancedShapes, kMaxInstancedShapes, "shapes");
        Shape s = def;
        const bool defMoves = def.objectToWorld.start != def.objectToWorld.end;
        if (instMoves && !defMoves && s.kind == ShapeKind::Triangles) {
            const glm::mat4 D = def.objectToWorld.start;
            const glm::mat3 N = glm::transpose(glm::inverse(glm::mat3(D)));
            for (glm::vec3& p : s.mesh.positions) p = glm::vec3(D * glm::vec4(p, 1.0f));
            for (glm::vec3& n : s.mesh.normals) n = N * n;
            // The object-space normal is cross(e1, e2): D's mirror, now in the
            // vertices, would turn it; the orientation turns it back.
            if (glm::determinant(glm::mat3(D)) < 0.0f) s.reverseOrientation = !s.reverseOrientation;
            s.objectToWorld = inst;
        } else {
            if (!productNoted && ((instMoves && s.objectToWorld.start != glm::mat4(1.0f)) ||
                                  (defMoves && !instIdentity))) {
                ctx.approximate(at, "ObjectInstance \"" + name + "\": the motion of a " +
                                        (instMoves ? "moving instance of a sphere, cylinder or disk placed inside "
                                                     "its definition"
                                                   : "moving definition under a transformed instance") +
                                        " is interpolated as one transform, the product of both, where pbrt "
                                        "interpolates each (a rotating instance's shape then moves along the "
                                        "chord, not the arc)");
                productNoted = true;
            }
            s.objectToWorld.start = inst.start * def.objectToWorld.start;
            s.objectToWorld.end = inst.end * def.objectToWorld.end;
            s.objectToWorld.startTime = inst.startTime;
            s.objectToWorld.endTime = inst.endTime;
        }
        s.where = at.fileLine();
        ctx.scene.shapes.push_back(std::move(s));
        checkShapeCoordinates(ctx.scene.shapes.back(), at, "ObjectInstance \"" + name + "\"");
    }
}

}  // namespace

void beginObject(Context& ctx, const std::string& name, const SourceLoc& at) {
    if (!ctx.definingObject.empty())
        fail(at, "ObjectBegin \"" + name + "\" inside the definition of \"" + ctx.definingObject +
                     "\" (pbrt-v4 does not nest object definitions)");
    if (auto it = ctx.objects.find(name); it != ctx.objects.end())
        fail(at, "ObjectBegin \"" + name + "\": the object is already defined at " + it->second.at.str());
    ctx.stack.push_back(PushedState{ctx.gs, false, at});
    ctx.definingObject = name;
    ctx.definitionFirstShape = ctx.scene.shapes.size();
    ctx.definitionStackDepth = ctx.stack.size();
    ctx.objects[name].at = at;
}

void endObject(Context& ctx, const SourceLoc& at) {
    if (ctx.definingObject.empty()) fail(at, "ObjectEnd without a matching ObjectBegin");
    if (ctx.stack.size() != ctx.definitionStackDepth)
        fail(at, "ObjectEnd closes the object \"" + ctx.definingObject + "\" before the " +
                     (ctx.stack.back().transformOnly ? "TransformBegin" : "AttributeBegin") + " at " +
                     ctx.stack.back().at.str());
    std::vector<Shape>& shapes = ctx.objects[ctx.definingObject].shapes;
    for (size_t i = ctx.definitionFirstShape; i < ctx.scene.shapes.size(); ++i)
        shapes.push_back(std::move(ctx.scene.shapes[i]));
    ctx.scene.shapes.resize(ctx.definitionFirstShape);
    ctx.gs = ctx.stack.back().state;
    ctx.stack.pop_back();
    ctx.definingObject.clear();
}

void instanceObject(Context& ctx, const std::string& name, const SourceLoc& at) {
    if (!ctx.definingObject.empty())
        fail(at, "ObjectInstance \"" + name + "\" inside the definition of \"" + ctx.definingObject +
                     "\" (pbrt-v4 refuses it too)");
    const AnimatedTransform inst = ctx.currentTransform();
    const std::string why = whyNotPlaceable(inst);
    if (!why.empty()) fail(at, "ObjectInstance \"" + name + "\": " + why);
    if (ctx.objects.count(name) == 0) {
        ctx.pendingInstances.push_back(PendingInstance{name, inst, at});
        return;
    }
    instantiate(ctx, name, inst, at);
}

void placePendingInstances(Context& ctx) {
    for (const PendingInstance& p : ctx.pendingInstances) instantiate(ctx, p.name, p.inst, p.at);
}

}  // namespace kdar::pbrt
