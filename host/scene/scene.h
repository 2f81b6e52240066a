// scene.h — the scene as kdar understands it, after parsing (pbrt_parser.h).
//
// Everything is in world space with pbrt-v4's conventions (left-handed camera
// space looking down +z). The parser resolves materials, transforms, named
// materials and area lights; the tracers (host/tracer/) turn this into their
// own acceleration structures. No pbrt syntax survives past the parser.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace kdar {

// A rigid-ish transform split the way pbrt-v4 decomposes it (T · R · S).
// Motion between two such transforms interpolates T and S linearly and R by
// normalised linear interpolation of the quaternions (nlerp, shortest arc):
// the same arc as pbrt's slerp with a slightly different speed profile, and
// computable with exact operations only (no trig). docs/scene-format.md says so.
struct DecomposedTransform {
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z
    glm::mat4 scale{1.0f};                       // symmetric stretch (pbrt's S)
};

struct AnimatedTransform {
    glm::mat4 start{1.0f};  // at startTime
    glm::mat4 end{1.0f};    // at endTime
    float startTime = 0.0f;
    float endTime = 1.0f;
    bool animated() const { return start != end; }
};

struct Camera {
    AnimatedTransform cameraToWorld;  // camera space: +z forward, +y up, left-handed
    float fovDegrees = 90.0f;         // of the shorter image axis, as in pbrt
    float lensRadius = 0.0f;
    float focalDistance = 1e6f;
    float shutterOpen = 0.0f;
    float shutterClose = 1.0f;
};

struct Film {
    int width = 1280;
    int height = 720;
    std::string filename = "kdar.exr";
};

enum class MaterialKind {
    Diffuse,        // Lambertian, reflectance
    Conductor,      // glossy metal: specular colour + roughness (microfacet lobe)
    CoatedDiffuse,  // diffuse base under a glossy dielectric coat
    Dielectric,     // approximated: rendered as a glossy coat over black (warned)
};

// The smallest roughness alpha the tracer's microfacet lobe takes (toGpuMaterial
// clamps to [this, 1]); the parser records every clamp as an approximation.
constexpr float kMinRoughnessAlpha = 0.05f;

struct Material {
    MaterialKind kind = MaterialKind::Diffuse;
    glm::vec3 reflectance{0.5f};  // diffuse albedo (Diffuse, CoatedDiffuse)
    glm::vec3 specular{0.0f};     // specular colour at normal incidence (Conductor, coats)
    // Conductor: the complex index eta + i·k per channel, whose Fresnel term the
    // tracer evaluates at every angle (pbrt-v4's FrComplex). A conductor given
    // by "reflectance" r has eta 1 and k = 2√r / √(1 − r), pbrt's conversion.
    glm::vec3 eta{1.0f}, k{0.0f};
    float roughness = 0.0f;       // pbrt "roughness" (alpha), 0 = mirror-like → clamped glossy
    std::string name;             // for messages
};

struct TriangleMesh {
    std::vector<glm::vec3> positions;    // object space
    std::vector<glm::uvec3> triangles;   // indices into positions, validated
};

enum class ShapeKind { Sphere, Triangles };

struct Shape {
    ShapeKind kind = ShapeKind::Triangles;
    float radius = 1.0f;                 // Sphere: centred at the object-space origin
    TriangleMesh mesh;                   // Triangles (disks and bilinear patches arrive tessellated)
    AnimatedTransform objectToWorld;     // motion blur per instance
    int material = 0;                    // index into Scene::materials
    glm::vec3 emission{0.0f};            // area light radiance L (0: not a light)
    bool twoSided = false;               // area light emits from both faces
    bool reverseOrientation = false;
    std::string where;                   // "file:line" of the Shape directive
    bool isAreaLight() const { return emission != glm::vec3(0.0f); }
};

enum class LightKind { Point, Distant, Infinite, ImageInfinite };

struct Light {
    LightKind kind = LightKind::Point;
    glm::vec3 radiance{1.0f};    // I (point), L (distant, infinite), "scale" applied
    glm::vec3 position{0.0f};    // Point: world position
    glm::vec3 direction{0.0f, 0.0f, 1.0f};  // Distant: world direction the light travels
    // ImageInfinite (pbrt-v4's ImageInfiniteLight): an equal-area square
    // environment map (OpenEXR), read when the scene is flattened for the
    // tracers (gpu_scene.cpp); radiance holds pbrt's "scale".
    std::string filename;                  // resolved path
    glm::mat4 lightToWorld{1.0f};          // the CTM at the LightSource
    std::string where;
};

// The deepest path kdar traces (pbrt's maxdepth above it is clamped, recorded):
// bounded so that a path stays within lavapipe's loop budget (docs/vulkan.md).
constexpr int kMaxPathDepth = 100;

struct Scene {
    Camera camera;
    Film film;
    int samplesPerPixel = 16;
    std::string samplerName;       // pbrt Sampler type, informational
    std::string integratorName;    // pbrt Integrator type as written
    // Path vertices shaded (pbrt's maxdepth): 1 = direct lighting, the
    // behaviour without an Integrator directive (docs/scene-format.md); 0 =
    // emission only; path-tracing integrators default to pbrt's 5.
    int maxDepth = 1;
    std::vector<Material> materials;  // [0] is the default diffuse 0.5
    std::vector<Shape> shapes;
    std::vector<Light> lights;        // point, distant, infinite (area lights live on shapes)
    std::vector<std::string> approximations;  // "file:line: what was approximated"
    std::string sourcePath;
    // Every file the scene was read from, in reading order: the scene file, its
    // Includes, PLY meshes (what a cache of its renders must key on).
    std::vector<std::string> inputFiles;

    int areaLightCount() const {
        int n = 0;
        for (const Shape& s : shapes) n += s.isAreaLight() ? 1 : 0;
        return n;
    }
    bool anythingMoves() const {
        if (camera.cameraToWorld.animated()) return true;
        for (const Shape& s : shapes)
            if (s.objectToWorld.animated()) return true;
        return false;
    }
    size_t triangleCount() const {
        size_t n = 0;
        for (const Shape& s : shapes) n += s.mesh.triangles.size();
        return n;
    }
};

// Interpolate an animated transform at absolute time `time` (clamped to its
// interval), by the decomposition rule above.
glm::mat4 interpolate(const AnimatedTransform& at, float time);
DecomposedTransform decompose(const glm::mat4& m);

}  // namespace kdar
