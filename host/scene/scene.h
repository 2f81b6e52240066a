// scene.h — the scene as kdar understands it, after parsing (pbrt_parser.h).
//
// Everything is in world space with pbrt-v4's conventions (left-handed camera
// space looking down +z). The parser resolves materials, transforms, named
// materials and area lights; the tracers (host/tracer/) turn this into their
// own acceleration structures. No pbrt syntax survives past the parser.
#pragma once

#include <limits>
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
    // pbrt-v4's OrthographicCamera: rays along +z from the camera-space points
    // (x, y, 0) of the screen window. The window [x0, x1] × [y0, y1]; all 0:
    // pbrt's default from the frame's aspect ratio a, [−a, a] × [−1, 1] for
    // a > 1, else [−1, 1] × [−1/a, 1/a].
    bool orthographic = false;
    glm::vec4 screenWindow{0.0f};
    float frameAspectRatio = 0.0f;  // pbrt's frameaspectratio; 0: the film's
    // pbrt-v4's SphericalCamera: every direction from the camera's origin, the
    // film by pbrt's "mapping" (camera.h); no lens, no field of view.
    enum class Spherical { No, EqualArea, Equirectangular };
    Spherical spherical = Spherical::No;
    // pbrt-v4's RealisticCamera: rays from the film through a lens system
    // (shaders/tracer/lens.h), focused at focalDistance (pbrt's
    // "focusdistance"), the lens dimensions sampling the exit pupil. Built at
    // the end of parsing (scene/lens_system.h), when the Film's diagonal is known.
    bool realistic = false;
    std::vector<double> lensTable;        // the lens file's numbers (mm, eta)
    float apertureDiameter = 1.0f;        // mm
    std::vector<glm::vec4> lensElements;  // LensSystem::elements (metres)
    std::vector<glm::vec4> exitPupilBounds;
};

struct Film {
    int width = 1280;
    int height = 720;
    std::string filename = "kdar.exr";
    float scale = 1.0f;  // earlier pbrt-v4's Film "scale": the image × it (applied with the imaging ratio)
    float iso = 100.0f;  // pbrt's PixelSensor: the image × exposure time × iso / 100 (applied to the emitters)
    // pbrt's maxcomponentvalue: each sample scaled so that its largest CIE XYZ
    // component is at most this (0: no clamp, pbrt's default of infinity).
    float maxComponentValue = 0.0f;
    // pbrt's whitebalance (kelvin; 0: none) with the cie1931 sensor: the image's
    // linear sRGB times whiteBalance (cie.h whiteBalanceRgb), applied to the
    // finished image as pbrt applies its outputRGBFromSensorRGB.
    float whiteBalanceKelvin = 0.0f;
    glm::mat3 whiteBalance{1.0f};
    float diagonal = 35.0f;  // mm: the film's physical size (pbrt's "diagonal"; a realistic camera's only)
    // pbrt's cropwindow as pixel bounds [x0, x0 + w) × [y0, y0 + h) of the film
    // (ceil of the NDC corners × the resolution, as pbrt): kdar renders and
    // writes only that w × h image. The whole film when no crop is given.
    int cropX = 0, cropY = 0, cropWidth = 0, cropHeight = 0;  // 0 × 0: the whole film
    int renderWidth() const { return cropWidth > 0 ? cropWidth : width; }
    int renderHeight() const { return cropHeight > 0 ? cropHeight : height; }
    // The rendered window of the film in [0, 1] (x, y, width, height) for the camera.
    glm::vec4 cropWindow() const {
        if (cropWidth <= 0) return glm::vec4(0.0f, 0.0f, 1.0f, 1.0f);
        return glm::vec4(float(cropX) / float(width), float(cropY) / float(height), float(cropWidth) / float(width),
                         float(cropHeight) / float(height));
    }
};

// pbrt-v4's sensor imaging ratio: the exposure time (shutterclose −
// shutteropen; 1 for a shutter that does not open, which pbrt refuses) × iso /
// 100, times earlier pbrt-v4's Film "scale". kdar applies it to the emitters.
inline double exposureTime(const Camera& c) {
    const double shutter = double(c.shutterClose) - double(c.shutterOpen);
    return shutter > 0.0 ? shutter : 1.0;
}
inline double imagingRatio(const Film& f, const Camera& c) {
    return exposureTime(c) * double(f.iso) / 100.0 * double(f.scale);
}

enum class MaterialKind {
    Diffuse,               // Lambertian, reflectance
    Conductor,             // metal: complex index eta + i·k, roughness (microfacet lobe or a mirror)
    CoatedDiffuse,         // a dielectric coat (ior, roughness) over a diffuse base (pbrt's LayeredBxDF, layered.h)
    Dielectric,            // glass: reflection and refraction at index ior, rough or specular
    DiffuseTransmission,   // Lambert reflection (reflectance) and transmission (transmittance)
    Mix,                   // one of two materials per path vertex (pbrt-v4's MixMaterial)
    ThinDielectric,        // a thin slab of index ior (pbrt-v4's thindielectric): specular reflection and pass-through
    CoatedConductor,       // a dielectric coat (ior, roughness) over a conductor (eta, k, baseRoughness), layered.h
};

// The smallest roughness alpha the tracer's microfacet lobe takes (toGpuMaterial
// clamps to [this, 1]): pbrt's threshold of a smooth surface, below which the
// lobe is a delta (kSmoothRoughnessAlpha), so only an alpha above 1 is ever
// clamped (recorded). It was 0.05 until 2026-12-24: the clamp every real scene
// with a near-mirror recorded (tests/tracer_materials_test.cpp checks the lobe
// down to 1.1e-3).
constexpr float kMinRoughnessAlpha = 1.0e-3f;
// Below this alpha a conductor or dielectric is a perfect mirror / smooth glass
// (pbrt-v4's TrowbridgeReitzDistribution::EffectivelySmooth).
constexpr float kSmoothRoughnessAlpha = 1e-3f;
// The most bounces and walks a coated material's estimator may take (pbrt's
// maxdepth and nsamples; both loop in every shading of the material).
constexpr int kMaxLayerDepth = 1000, kMaxLayerSamples = 256;
// The most nested mix materials (TR_MIX_DEPTH in shaders/tracer/bsdf.h).
constexpr int kMaxMixDepth = 8;

struct Material {
    MaterialKind kind = MaterialKind::Diffuse;
    glm::vec3 reflectance{0.5f};  // diffuse albedo (Diffuse, CoatedDiffuse, DiffuseTransmission)
    glm::vec3 specular{0.0f};     // specular colour at normal incidence (Conductor, coats)
    glm::vec3 transmittance{0.0f};  // DiffuseTransmission
    // Conductor: the complex index eta + i·k per channel, whose Fresnel term the
    // tracer evaluates at every angle (pbrt-v4's FrComplex). A conductor given
    // by "reflectance" r has eta 1 and k = 2√r / √(1 − r), pbrt's conversion.
    glm::vec3 eta{1.0f}, k{0.0f};
    float ior = 1.5f;             // Dielectric: index inside over outside (at 532 nm); coats: the coat's
    // Dielectric, ThinDielectric, the coats: the index at each channel's wavelength
    // (630/532/465 nm; ior is the 532 nm one); unequal, a path through it follows one
    // channel (dispersion).
    glm::vec3 iorRgb{1.5f};
    float roughness = 0.0f;       // pbrt "roughness" (alpha); see kMinRoughnessAlpha, kSmoothRoughnessAlpha
    // Conductor, Dielectric: pbrt's vroughness alpha where it differs from uroughness's
    // (roughness, then the alpha along dpdu): an anisotropic lobe. < 0: isotropic.
    float vRoughness = -1.0f;
    float baseRoughness = 0.0f;   // CoatedConductor: the conductor's alpha (the coat's is roughness)
    bool smooth = false;          // Conductor, Dielectric, a coat: a delta lobe (alpha below kSmoothRoughnessAlpha, or ior 1)
    bool baseSmooth = false;      // CoatedConductor: the conductor is a mirror
    // Coated materials (pbrt-v4's LayeredBxDF, shaders/tracer/layered.h): the
    // layer's thickness and the random walks' bounces and count.
    float thickness = 0.01f;
    int thicknessTexture = -1;  // coated: a float texture of the thickness, evaluated per hit (-1: none)
    int layerMaxDepth = 10, layerSamples = 1;
    glm::vec3 albedo{0.0f};  // the medium between the layers (0: none)
    float g = 0.0f;          // its Henyey–Greenstein asymmetry, in [−0.99, 0.99]
    // Textures (Scene::textures, -1: none) evaluated at each hit in place of
    // reflectance (a conductor's: its index from it) / transmittance; of the
    // alphas of roughness / baseRoughness (pbrt's remap already applied; the
    // tracer decides smoothness and clamps per hit); of a mix's amount.
    int reflectanceTexture = -1, transmittanceTexture = -1;
    int roughnessTexture = -1, baseRoughnessTexture = -1;
    // A conductor's or dielectric's vroughness alpha where its roughness is
    // textured and uroughness ≠ vroughness (roughnessTexture is then u's): the
    // anisotropic lobe, per hit.
    int vRoughnessTexture = -1;
    int displacementTexture = -1;  // pbrt's "displacement": bump mapping
    // pbrt's "normalmap": an RGB image texture (linear, repeat, no clamp) whose
    // 2·rgb − 1 is the shading normal in the frame (dpdu, n); it wins over a displacement.
    int normalMapTexture = -1;
    int mixA = 0, mixB = 0;       // Mix: material indices; B is chosen with probability mixAmount
    float mixAmount = 0.5f;
    int mixAmountTexture = -1;
    std::string name;             // for messages
    std::string definedAt;        // "file:line:column" of its definition, for messages
};

struct TriangleMesh {
    std::vector<glm::vec3> positions;    // object space
    std::vector<glm::uvec3> triangles;   // indices into positions, validated
    std::vector<glm::vec2> uv;           // per vertex, or empty: pbrt's (0,0), (1,0), (1,1) per triangle
    // Shading normals (pbrt's "N", PLY nx ny nz) per vertex, object space, as
    // given (not normalised), or empty: shaded with the geometric normal.
    std::vector<glm::vec3> normals;
};

// pbrt-v4 textures (Texture directive), evaluated by shaders/tracer/texture.h.
// Float textures are stored as grey RGB; every texture's value is RGB.
// Sqrt (sqrt(max(a, 0))) is no pbrt class: pbrt's RoughnessToAlpha applied to a
// textured roughness.
// DirectionMix, Dots, FBm, Wrinkled, Windy and Marble are pbrt-v4's
// directionmix, dots, fbm, wrinkled, windy and marble (shaders/tracer/noise.h,
// texture.h).
// Pending is a reference to a texture defined later in the file, only while
// parsing (pbrt_textures.cpp resolvePendingTextures).
enum class TextureKind { Constant, Image, Checkerboard, Scale, Mix, Sqrt, DirectionMix, Dots, FBm, Wrinkled, Windy, Marble,
                         Pending };
// How a 2D texture (image, checkerboard, dots) finds (s, t): pbrt-v4's
// "uv", "spherical", "cylindrical" and "planar" mappings; Point3D is a 3D
// checkerboard's texture-space point.
enum class TextureMapping { UV, Spherical, Cylindrical, Planar, Point3D };
// The most textures and values one material texture may combine (the
// registers of shaders/tracer/texture.h, TR_TEX_REGISTERS).
constexpr int kMaxTextureOps = 8;
// The most octaves of an fbm or wrinkled texture (shaders/tracer/noise.h,
// TR_NOISE_MAX_OCTAVES: beyond ~30 the octaves are finer than float resolution).
constexpr int kMaxNoiseOctaves = 32;
enum class TextureWrap { Repeat, Black, Clamp };

struct Texture {
    TextureKind kind = TextureKind::Constant;
    glm::vec3 value{0.0f};      // Constant
    // Operands (indices into Scene::textures, each defined before this one):
    // Checkerboard tex1, tex2; Scale tex, scale; Mix tex1, tex2, amount;
    // DirectionMix tex1, tex2; Dots outside, inside.
    int a = -1, b = -1, amount = -1;
    // Image, Checkerboard, Dots: (s, t) = (su·u + du, sv·v + dv) (pbrt's "uv"
    // mapping); planar: (du + q·v1, dv + q·v2), q the point in texture space.
    TextureMapping mapping = TextureMapping::UV;
    float su = 1.0f, sv = 1.0f, du = 0.0f, dv = 0.0f;
    glm::vec3 v1{1.0f, 0.0f, 0.0f}, v2{0.0f, 1.0f, 0.0f};
    // Texture space from world space: the inverse of the CTM at the Texture
    // directive (spherical, cylindrical, planar mappings; FBm, Wrinkled, Windy, Marble;
    // a 3D checkerboard).
    glm::mat4 textureFromWorld{1.0f};
    glm::vec3 direction{0.0f, 1.0f, 0.0f};  // DirectionMix: unit, world space (a weighs |n·direction|)
    float omega = 0.5f;                     // FBm, Wrinkled, Marble: pbrt's "roughness"
    int octaves = 8;                        // FBm, Wrinkled, Marble
    float marbleScale = 1.0f, variation = 0.2f;  // Marble
    // Image: the file (read when the scene is flattened, tracer/texture_images.cpp),
    // its encoding, the value's scale, then invert (1 − v). A float texture
    // reads the image's first channel.
    std::string filename;
    enum class Encoding { Default, Linear, SRGB, Gamma } encoding = Encoding::Default;  // Default: sRGB for PNG
    float gamma = 1.0f;
    TextureWrap wrap = TextureWrap::Repeat;
    float scale = 1.0f;
    bool invert = false;
    bool isFloat = false;
    bool normalMap = false;  // read as pbrt reads a normal map: RGB required, values kept below 0
    std::string name;   // for messages ("" for the constants kdar makes of plain values)
    std::string where;  // "file:line:column" of its definition
};

// Sphere, Cylinder and Disk are intersected exactly (shaders/tracer/intersect.h);
// every other shape arrives as triangles.
enum class ShapeKind { Sphere, Triangles, Cylinder, Disk };

struct Shape {
    ShapeKind kind = ShapeKind::Triangles;
    float radius = 1.0f;                 // Sphere, Cylinder, Disk: about the object-space origin / z axis
    // Cylinder, Sphere: the extent along z (zmin < zmax; a cylinder's must be
    // finite; a sphere's is clamped to ±radius, so the defaults are the whole sphere).
    float zmin = -std::numeric_limits<float>::infinity(), zmax = std::numeric_limits<float>::infinity();
    float height = 0.0f;                 // Disk: the plane z = height
    float innerRadius = 0.0f;            // Disk: an annulus from here to radius (0: the whole disk)
    float phimaxTurns = 1.0f;            // Sphere, Cylinder, Disk: phimax as a fraction of a turn, in (0, 1]
    TriangleMesh mesh;                   // Triangles (bilinear patches arrive as two triangles each)
    AnimatedTransform objectToWorld;     // motion blur per instance
    int material = 0;                    // index into Scene::materials
    glm::vec3 emission{0.0f};            // area light radiance L (0: not a light)
    bool twoSided = false;               // area light emits from both faces
    bool reverseOrientation = false;
    // pbrt's "alpha": a float texture (Scene::textures, -1: none) whose value
    // below 1 masks the shape out stochastically (shaders/tracer/alpha.h).
    int alphaTexture = -1;
    std::string where;                   // "file:line" of the Shape directive
    bool isAreaLight() const { return emission != glm::vec3(0.0f); }
};

enum class LightKind { Point, Distant, Infinite, ImageInfinite, Spot, Goniometric, Projection };

struct Light {
    LightKind kind = LightKind::Point;
    glm::vec3 radiance{1.0f};    // I (point, spot), L (distant, infinite), "scale" and "power" applied
    glm::vec3 position{0.0f};    // Point, Spot: world position
    // Spot (pbrt-v4's SpotLight): the intensity I · smoothstep(cos θ; cosFalloffEnd,
    // cosFalloffStart), θ measured in the light's own space: cos θ =
    // (A⁻¹v · axis) / |A⁻¹v| for v = p − position, A the CTM's linear part.
    glm::mat3 spotFromWorld{1.0f};         // A⁻¹
    glm::vec3 spotAxis{0.0f, 0.0f, 1.0f};  // normalize(to − from), before the CTM
    float cosFalloffEnd = 0.0f;            // cos(coneangle)
    float cosFalloffStart = 0.0f;          // cos(coneangle − conedeltaangle)
    glm::vec3 direction{0.0f, 0.0f, 1.0f};  // Distant: world direction the light travels
    // ImageInfinite (pbrt-v4's ImageInfiniteLight): an equal-area square
    // environment map (OpenEXR), read when the scene is flattened for the
    // tracers (gpu_scene.cpp); radiance holds pbrt's "scale".
    // Goniometric, Projection (pbrt-v4's): point lights at the CTM's origin
    // whose intensity is an image over directions (tracer/image_lights.h),
    // read when the scene is flattened; radiance holds I × scale (goniometric)
    // or scale (projection), before "power" (> 0: applied with the image).
    std::string filename;                  // resolved path (empty: a goniometric light without one)
    glm::mat4 lightToWorld{1.0f};          // the CTM at the LightSource
    // ImageInfinite with pbrt's "portal": light only along the rays that pass
    // through the parallelogram portalCorner + s·portalEdge1 + t·portalEdge2
    // (s, t in [0, 1]; world space: pbrt's p0, p0→p1, p0→p3) coming from the
    // side its normal faces (pbrt's portal frame's z, p03 × p01, unit).
    bool hasPortal = false;
    glm::vec3 portalNormal{0.0f, 0.0f, 1.0f};
    glm::vec3 portalCorner{0.0f}, portalEdge1{0.0f}, portalEdge2{0.0f};
    // ImageInfinite made of a constant "L" with a portal (no filename): pbrt-v4
    // makes a 1 × 1 image of L's RGB; radiance then holds L × scale.
    bool uniformMap = false;
    // ImageInfinite from a file: pbrt-v4's "illuminance" (> 0: the map scaled, when it
    // is read, so that pbrt's measure of its upper hemisphere gives it; gpu_scene.cpp).
    float illuminance = -1.0f;
    float power = -1.0f;                   // Goniometric, Projection: pbrt's "power"
    float fovDegrees = 90.0f;              // Projection: the image's field of view (its shorter axis)
    std::string where;
};

// What `kdar render` and `kdar info` say of a scene without an Integrator
// directive (kdar's default differs from pbrt-v4's on purpose: the paper's
// scenes are direct lighting; docs/scene-format.md).
inline std::string noIntegratorNote() {
    return "no Integrator directive: kdar renders direct lighting (maxdepth 1), where pbrt-v4 would path trace "
           "(its default \"volpath\", maxdepth 5); add Integrator \"path\" for global illumination";
}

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
    std::vector<Texture> textures;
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
