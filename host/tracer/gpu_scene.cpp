// gpu_scene.cpp — Scene → flat buffers (see gpu_scene.h, docs/tracers.md).
#include "tracer/gpu_scene.h"
#include "tracer/gpu_textures.h"
#include "tracer/image_lights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include <fmt/format.h>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "kdar/luminance.h"
#include "tracer/bvh_build.h"

namespace kdar {
namespace {

using shader::TrAffine;

// No denormal reaches the devices (one may flush it, the other not): 0 instead.
float noDenormal(float v) { return std::fabs(v) < std::numeric_limits<float>::min() ? 0.0f : v; }

TrAffine rowsOf(const glm::mat4& m) {
    TrAffine a;
    a.r0 = glm::vec4(m[0][0], m[1][0], m[2][0], m[3][0]);
    a.r1 = glm::vec4(m[0][1], m[1][1], m[2][1], m[3][1]);
    a.r2 = glm::vec4(m[0][2], m[1][2], m[2][2], m[3][2]);
    return a;
}

// T, unit quaternion (x, y, z, w) and S with R(q)·S = the matrix's linear part:
// the rotation from scene's decompose(), S recomputed from the normalised q in
// double so that T·R(q)·S reproduces the matrix to float precision.
void decomposeForUpload(const glm::mat4& m, glm::vec4& t, glm::vec4& q, glm::vec4 s[3]) {
    DecomposedTransform d = decompose(m);
    glm::dquat dq(d.rotation.w, d.rotation.x, d.rotation.y, d.rotation.z);
    dq = glm::normalize(dq);
    glm::dmat3 R = glm::mat3_cast(dq);
    glm::dmat3 M = glm::dmat3(glm::mat3(m));
    glm::dmat3 S = glm::transpose(R) * M;
    t = glm::vec4(glm::vec3(m[3]), 0.0f);
    q = glm::vec4(float(dq.x), float(dq.y), float(dq.z), float(dq.w));
    for (int r = 0; r < 3; ++r) s[r] = glm::vec4(float(S[0][r]), float(S[1][r]), float(S[2][r]), 0.0f);
}

void setStatic(shader::GpuMotion& g, const TrAffine& fwd) {
    g.fwd[0] = fwd.r0;
    g.fwd[1] = fwd.r1;
    g.fwd[2] = fwd.r2;
    TrAffine inv = shader::trInvertAffine(fwd);
    g.inv[0] = inv.r0;
    g.inv[1] = inv.r1;
    g.inv[2] = inv.r2;
}

struct Box {
    glm::vec3 lo{INFINITY}, hi{-INFINITY};
    void add(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
};

// World bound of an object box over the motion: the 8 corners at 65 times; a
// rotating motion's corners travel on arcs, so that bound is padded by 0.2 % of
// the largest corner radius (the sagitta of 1/64 of a half turn is 0.03 %).
// `farthest`: the largest |coordinate| of the corners, before the padding.
Box worldBoundOverMotion(const shader::GpuMotion& g, const glm::vec3& lo, const glm::vec3& hi, float& farthest) {
    Box b;
    bool animated = g.times.w != 0.0f;
    int steps = animated ? 65 : 1;
    float radius = 0.0f;
    for (int k = 0; k < steps; ++k) {
        float time = animated ? g.times.x + (g.times.y - g.times.x) * float(k) / float(steps - 1) : 0.0f;
        shader::TrXform x = shader::trMotionAt(g, time);
        for (int c = 0; c < 8; ++c) {
            glm::vec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
            glm::vec3 w = shader::trXfPoint(x.fwd, p);
            b.add(w);
            radius = std::max(radius, glm::length(shader::trXfVector(x.fwd, p)));
        }
    }
    float pad = (animated && g.q0 != g.q1) ? 2e-3f * radius : 0.0f;
    float m = std::max({std::fabs(b.lo.x), std::fabs(b.lo.y), std::fabs(b.lo.z), std::fabs(b.hi.x),
                        std::fabs(b.hi.y), std::fabs(b.hi.z)});
    farthest = m;
    pad += 1e-5f * m + 1e-6f;
    b.lo -= pad;
    b.hi += pad;
    return b;
}

// A portal's 16 floats (scene_abi.h): its corner, edges e1, e2, the dual
// vectors f1, f2 of the edges in their plane (f_i · e_j = δ_ij: a point's
// parallelogram coordinates are (q − corner) · f), and its area.
void appendPortal(const Light& l, float* out) {
    const glm::dvec3 e1(l.portalEdge1), e2(l.portalEdge2);
    const double g11 = glm::dot(e1, e1), g12 = glm::dot(e1, e2), g22 = glm::dot(e2, e2);
    const double det = g11 * g22 - g12 * g12;  // |e1 × e2|², > 0: the parser refused collinear points
    const glm::dvec3 f1 = (g22 * e1 - g12 * e2) / det, f2 = (g11 * e2 - g12 * e1) / det;
    const glm::vec3 v[5] = {l.portalCorner, l.portalEdge1, l.portalEdge2, glm::vec3(f1), glm::vec3(f2)};
    for (int k = 0; k < 5; ++k)
        for (int c = 0; c < 3; ++c) out[k * 3 + c] = v[k][c];
    out[15] = float(std::sqrt(det));
}

// pbrt-v4's "illuminance" E of an image infinite light: the factor E / k_e,
// k_e = 2π/N · Σ Y(texel) cos θ over the N texels whose centre maps to the upper
// hemisphere of the light's space (pbrt's EqualAreaSquareToSphere, z = cos θ:
// z = sign(s)(1 − r²), s = 1 − (|2u − 1| + |2v − 1|), r = 1 − |s|), raw texels as
// pbrt sums them. (pbrt's 2π/N where the texels' solid angle is 4π/N: a constant
// map measures π/2 per unit where a uniform light's k_e is π; kdar follows pbrt.)
// 1 without an illuminance.
float illuminanceScale(const Light& l, const Image& img) {
    if (!(l.illuminance > 0.0f)) return 1.0f;
    const size_t w = size_t(img.width), h = size_t(img.height);
    double k = 0.0;
    for (size_t y = 0; y < h; ++y)
        for (size_t x = 0; x < w; ++x) {
            const double s = 1.0 - (std::fabs(2.0 * (double(x) + 0.5) / double(w) - 1.0) +
                                    std::fabs(2.0 * (double(y) + 0.5) / double(h) - 1.0));
            if (!(s > 0.0)) continue;
            const double r = 1.0 - s;
            const float* t = &img.rgb[3 * (y * w + x)];
            k += srgbLuminance(t[0], t[1], t[2]) * (1.0 - r * r);
        }
    k *= 2.0 * M_PI / double(w * h);
    if (!(k > 0.0))
        throw Error(fmt::format("{}: LightSource \"infinite\": 'illuminance' {:g}, but {}'s upper hemisphere is black "
                                "(no scale gives it)",
                                l.where, double(l.illuminance), l.filename));
    return float(double(l.illuminance) / k);
}

// An image infinite light's map and sampling tables appended to `data` in the
// layout of scene_abi.h (kdarImages); its GpuLight points at them.
shader::GpuLight appendEnvironmentMap(const Light& l, std::vector<float>& data) {
    Image img;
    if (l.uniformMap) {  // a constant L with a portal: one texel of 1, times radiance (L × scale)
        img = Image(1, 1);
        img.rgb = {1.0f, 1.0f, 1.0f};
    } else {
        try {
            img = readExr(l.filename);
        } catch (const Error& e) {
            throw Error(l.where + ": LightSource \"infinite\": " + e.what());
        }
    }
    if (img.width != img.height)
        throw Error(fmt::format("{}: LightSource \"infinite\": {} is {}x{}, not square: pbrt-v4's image infinite "
                                "lights take an equal-area (square) environment map",
                                l.where, l.filename, img.width, img.height));
    const size_t n = size_t(img.width), texels = n * n;
    const size_t o = data.size();
    if (o + 18 + texels * 7 + n + 16 > size_t(UINT32_MAX))
        throw Error(l.where + ": LightSource \"infinite\": the environment maps exceed 2^32 floats");
    const glm::mat3 toLight = glm::mat3(glm::inverse(l.lightToWorld)), toWorld = glm::mat3(l.lightToWorld);
    const glm::vec3 radiance = l.radiance * illuminanceScale(l, img);
    data.resize(o + 18 + texels * 4 + n + texels + (l.hasPortal ? 16 : 0));
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            data[o + size_t(r) * 3 + c] = toLight[c][r];  // rows: glm is column-major
            data[o + 9 + size_t(r) * 3 + c] = toWorld[c][r];
        }
    // Radiance × scale (refused where not finite), negative texels clamped to 0
    // as pbrt-v4 does (ClampZero), the channel mean f per texel.
    std::vector<double> f(texels);
    double total = 0.0, sum[3] = {0.0, 0.0, 0.0};
    for (size_t t = 0; t < texels; ++t) {
        for (int c = 0; c < 3; ++c) {
            const float texel = img.rgb[t * 3 + c];
            if (!std::isfinite(texel))
                throw Error(fmt::format("{}: LightSource \"infinite\": {}: texel ({}, {}) is {}: the map must be finite",
                                        l.where, l.filename, t % n, t / n, double(texel)));
            const float v = std::max(texel, 0.0f) * radiance[c];
            if (!std::isfinite(v))
                throw Error(fmt::format("{}: LightSource \"infinite\": {}: texel ({}, {}) = {:g} times scale {:g} "
                                        "overflows single precision",
                                        l.where, l.filename, t % n, t / n, double(texel), double(radiance[c])));
            data[o + 18 + t * 3 + c] = v;
            sum[c] += v;
        }
        f[t] = (double(data[o + 18 + t * 3]) + data[o + 19 + t * 3] + data[o + 20 + t * 3]) / 3.0;
        total += f[t];
    }
    const size_t pdf = o + 18 + texels * 3, marginal = pdf + texels, conditional = marginal + n;
    for (size_t j = 0; j < n; ++j) {
        double row = 0.0;
        for (size_t i = 0; i < n; ++i) row += f[j * n + i];
        double run = 0.0;
        for (size_t i = 0; i < n; ++i) {
            run += f[j * n + i];
            data[conditional + j * n + i] = row > 0.0 ? float(run / row) : float(i + 1) / float(n);
            data[pdf + j * n + i] = total > 0.0 ? float(f[j * n + i] * double(texels) / total) : 0.0f;
        }
        data[conditional + j * n + n - 1] = 1.0f;
    }
    double run = 0.0;
    for (size_t j = 0; j < n; ++j) {
        for (size_t i = 0; i < n; ++i) run += f[j * n + i];
        data[marginal + j] = total > 0.0 ? float(run / total) : float(j + 1) / float(n);
    }
    data[marginal + n - 1] = 1.0f;
    shader::GpuLight g{};
    g.radiance = glm::vec4(float(sum[0] / texels), float(sum[1] / texels), float(sum[2] / texels), 0.0f);
    g.kind = glm::uvec4(TR_LIGHT_IMAGE, uint32_t(o), uint32_t(n), total > 0.0 ? 0u : 1u);
    if (l.hasPortal) {
        g.vec = glm::vec4(l.portalNormal, 1.0f);
        appendPortal(l, &data[conditional + texels]);
    }
    return g;
}

}  // namespace

void checkEnvironmentMaps(const Scene& scene) {
    for (const Light& l : scene.lights)
        if (l.kind == LightKind::ImageInfinite) {
            std::vector<float> scratch;
            (void)appendEnvironmentMap(l, scratch);
        }
}

namespace {

static_assert(kMinRoughnessAlpha == TR_MIN_ALPHA && kSmoothRoughnessAlpha == TR_SMOOTH_ALPHA,
              "scene.h's alpha limits are the ones shading.h applies to textured alphas");

shader::GpuMaterial toGpuMaterial(const Material& m) {
    shader::GpuMaterial g{};
    glm::vec3 spec = m.specular;
    glm::vec3 diffuse = m.reflectance;
    uint32_t kind = TR_MAT_DIFFUSE;
    switch (m.kind) {
        case MaterialKind::Diffuse: kind = TR_MAT_DIFFUSE; break;
        case MaterialKind::Conductor: kind = TR_MAT_CONDUCTOR; break;
        case MaterialKind::CoatedDiffuse: kind = TR_MAT_COATED; break;
        case MaterialKind::Dielectric: kind = TR_MAT_DIELECTRIC; break;
        case MaterialKind::DiffuseTransmission: kind = TR_MAT_DIFFUSE_TRANSMISSION; break;
        case MaterialKind::Mix: kind = TR_MAT_MIX; break;
        case MaterialKind::CoatedConductor: kind = TR_MAT_COATED_CONDUCTOR; break;
        case MaterialKind::ThinDielectric: kind = TR_MAT_THIN_DIELECTRIC; break;
    }
    // A coat without a specular colour: F0 of an index-1.5 dielectric.
    if (kind == TR_MAT_COATED && spec == glm::vec3(0.0f)) spec = glm::vec3(0.04f);
    if (kind == TR_MAT_DIELECTRIC) diffuse = glm::vec3(0.0f);
    if (kind == TR_MAT_DIFFUSE_TRANSMISSION) spec = m.transmittance;
    // (an amount below FLT_MIN is 0: no denormal reaches the devices)
    if (kind == TR_MAT_MIX)
        diffuse = glm::vec3(m.mixAmount < std::numeric_limits<float>::min() ? 0.0f : m.mixAmount, 0.0f, 0.0f);
    const bool layered = kind == TR_MAT_COATED || kind == TR_MAT_COATED_CONDUCTOR;
    // Alphas clamped to [kMinRoughnessAlpha, 1] (recorded by the parser); a
    // layer's smooth interface is alpha 0 (layered.h).
    float alpha = std::clamp(m.roughness, kMinRoughnessAlpha, 1.0f);
    if (layered && m.smooth) alpha = 0.0f;
    float baseAlpha = 0.0f;
    if (kind == TR_MAT_COATED_CONDUCTOR && !m.baseSmooth) baseAlpha = std::clamp(m.baseRoughness, kMinRoughnessAlpha, 1.0f);
    // (a medium between a coated conductor's smooth layers scatters: not a delta material)
    const bool medium = m.albedo != glm::vec3(0.0f) && m.thickness >= std::numeric_limits<float>::min();
    const bool delta = (m.smooth && (kind == TR_MAT_CONDUCTOR || kind == TR_MAT_DIELECTRIC)) ||
                       kind == TR_MAT_THIN_DIELECTRIC ||
                       (kind == TR_MAT_COATED_CONDUCTOR && m.smooth && m.baseSmooth && !medium);
    // An anisotropic lobe (conductor, dielectric): the alpha along n × dpdu, clamped alike;
    // equal after the clamps it is isotropic.
    float alphaY = 0.0f;
    if ((kind == TR_MAT_CONDUCTOR || kind == TR_MAT_DIELECTRIC) && !m.smooth && m.vRoughness >= 0.0f &&
        m.roughnessTexture < 0) {
        alphaY = std::clamp(m.vRoughness, kMinRoughnessAlpha, 1.0f);
        if (alphaY == alpha) alphaY = 0.0f;
    }
    g.diffuse = glm::vec4(diffuse, baseAlpha);
    g.specular = glm::vec4(spec, alpha);
    g.aniso = glm::vec4(0.0f, 0.0f, 0.0f, alphaY);
    if (layered) g.coatEta = glm::vec4(m.iorRgb, 0.0f);
    uint32_t z = 0u, w = 0u;
    if (kind == TR_MAT_MIX) z = uint32_t(m.mixA), w = uint32_t(m.mixB);
    if (layered) z = uint32_t(m.layerMaxDepth), w = uint32_t(m.layerSamples);
    g.kind = glm::uvec4(kind, delta ? 1u : 0u, z, w);
    g.eta = glm::vec4(kind == TR_MAT_DIELECTRIC || kind == TR_MAT_THIN_DIELECTRIC ? m.iorRgb : m.eta,
                      layered ? m.ior : 0.0f);
    // (a thickness below FLT_MIN is 0, as pbrt's: no denormal reaches the devices)
    g.k = glm::vec4(m.k, layered && m.thickness >= std::numeric_limits<float>::min() ? m.thickness : 0.0f);
    if (layered && g.k.w > 0.0f) {  // a medium needs a layer to fill (an albedo below FLT_MIN is none)
        g.medium = glm::vec4(noDenormal(m.albedo.x), noDenormal(m.albedo.y), noDenormal(m.albedo.z), noDenormal(m.g));
    }
    return g;
}

}  // namespace

shader::GpuMotion toGpuMotion(const AnimatedTransform& at) {
    shader::GpuMotion g{};
    decomposeForUpload(at.start, g.t0, g.q0, g.s0);
    if (!at.animated()) {
        g.t1 = g.t0;
        g.q1 = g.q0;
        for (int r = 0; r < 3; ++r) g.s1[r] = g.s0[r];
        setStatic(g, rowsOf(at.start));
        g.times = glm::vec4(at.startTime, at.endTime, 0.0f, 0.0f);
        return g;
    }
    decomposeForUpload(at.end, g.t1, g.q1, g.s1);
    if (glm::dot(g.q0, g.q1) < 0.0f) g.q1 = -g.q1;  // shortest arc
    float span = at.endTime - at.startTime;
    g.times = glm::vec4(at.startTime, at.endTime, span > 0.0f ? 1.0f / span : 0.0f, 1.0f);
    setStatic(g, shader::trMotionAt(g, at.startTime).fwd);  // informational for animated motions
    return g;
}

GpuScene buildGpuScene(const Scene& scene, const RenderSpace& space, int width, int height, std::uint32_t seed) {
    GpuScene out;
    // The scene's extent: its largest |world coordinate| (shapes over their
    // motion, point lights, the camera). Shadow rays start 1e-4 of min(1, it)
    // (plus 1e-4 of |p|) off the surface: the same offset as ever for scenes of
    // size 1 and more, one that shrinks with a smaller scene.
    float extent = 0.0f;
    auto grow = [&extent](const glm::vec3& v) {
        extent = std::max(extent, std::max(std::max(std::fabs(v.x), std::fabs(v.y)), std::fabs(v.z)));
    };
    TextureProgramBuilder textures(scene);
    for (const Material& m : scene.materials) {
        shader::GpuMaterial g = toGpuMaterial(m);
        const std::string user = m.definedAt + ": material \"" + m.name + "\"";
        // (first op, op count) of a texture program; (0, 0): none.
        auto program = [&](int texture) { return texture >= 0 ? textures.program(texture, user) : glm::uvec2(0u); };
        const int alphaOrAmount = m.kind == MaterialKind::Mix ? m.mixAmountTexture : m.roughnessTexture;
        g.tex = glm::uvec4(program(m.reflectanceTexture), program(m.transmittanceTexture));
        g.tex2 = glm::uvec4(program(alphaOrAmount), program(m.baseRoughnessTexture));
        g.tex3 = glm::uvec4(program(m.displacementTexture), program(m.normalMapTexture));
        g.tex4 = glm::uvec4(program(m.thicknessTexture), program(m.vRoughnessTexture));
        out.materials.push_back(g);
    }
    if (out.materials.empty()) out.materials.push_back(toGpuMaterial(Material{}));
    // Each shape's alpha mask: its program packed as first op << 4 | op count (scene_abi.h).
    std::vector<std::uint32_t> alphaPrograms;
    for (const Shape& s : scene.shapes) {
        if (s.alphaTexture < 0) {
            alphaPrograms.push_back(0u);
            continue;
        }
        const glm::uvec2 p = textures.program(s.alphaTexture, s.where + ": Shape's alpha");
        if (p.x >= (1u << 28)) throw Error(s.where + ": Shape's alpha: the scene's texture programs exceed 2^28 ops");
        alphaPrograms.push_back(p.x << 4u | p.y);
    }
    out.texOps = std::move(textures.ops);
    std::vector<float> texels = std::move(textures.texels);

    const Camera& cam = scene.camera;
    out.camera.motion = toGpuMotion(cam.cameraToWorld);
    // A crop window renders part of the film: the whole film's aspect is that
    // of the image over the window's share of the film.
    const glm::vec4 crop = scene.film.cropWindow();
    float aspect = (float(width) / crop.z) / (float(height) / crop.w);
    float hx = aspect > 1.0f ? aspect : 1.0f, hy = aspect > 1.0f ? 1.0f : 1.0f / aspect;
    float tanHalf = float(std::tan(double(cam.fovDegrees) * 0.5 * 3.14159265358979323846 / 180.0));
    float lensRadius = space.has(Dim::LensU) ? cam.lensRadius : 0.0f;
    out.camera.lens = glm::vec4(tanHalf, hx, hy, lensRadius);
    out.camera.shutter = glm::vec4(cam.focalDistance, cam.shutterOpen, cam.shutterClose, 0.0f);
    out.camera.film = glm::vec4(float(width), float(height), 0.0f, 0.0f);
    // scene_abi.h: the screen window's half extents and centre (pbrt-v4's
    // CameraBase; a perspective camera's default, a centred window of the film's
    // aspect, is the lens above exactly).
    const bool windowed = cam.orthographic || cam.screenWindow != glm::vec4(0.0f) || cam.frameAspectRatio > 0.0f;
    if (windowed && !cam.realistic && cam.spherical == Camera::Spherical::No) {
        glm::vec4 w = cam.screenWindow;
        if (w == glm::vec4(0.0f)) {
            const float a = cam.frameAspectRatio > 0.0f ? cam.frameAspectRatio : aspect;
            w = a > 1.0f ? glm::vec4(-a, a, -1.0f, 1.0f) : glm::vec4(-1.0f, 1.0f, -1.0f / a, 1.0f / a);
        }
        out.camera.lens = glm::vec4(cam.orthographic ? 1.0f : tanHalf, 0.5f * (w.y - w.x), 0.5f * (w.w - w.z), lensRadius);
        if (cam.orthographic) out.camera.shutter.w = TR_CAMERA_ORTHOGRAPHIC;
        out.camera.film.z = 0.5f * (w.x + w.y);
        out.camera.film.w = 0.5f * (w.z + w.w);
    }
    if (cam.spherical != Camera::Spherical::No)  // camera.h: the whole film's directions, no window or lens
        out.camera.shutter.w =
            cam.spherical == Camera::Spherical::EqualArea ? TR_CAMERA_SPHERICAL_EQUAL_AREA : TR_CAMERA_SPHERICAL_EQUIRECT;
    out.camera.crop = crop;
    if (cam.realistic) {  // lens.h: the film's physical extent, the interfaces and the exit pupil bounds
        const double filmW = double(width) / double(crop.z), filmH = double(height) / double(crop.w);
        const double aspect = filmH / filmW, diagonal = double(scene.film.diagonal) / 1000.0;
        const double x = std::sqrt(diagonal * diagonal / (1.0 + aspect * aspect));
        out.camera.shutter.w = TR_CAMERA_REALISTIC;
        out.camera.lens = glm::vec4(1.0f, 1.0f, 1.0f, 0.0f);
        out.camera.realistic = glm::vec4(float(x), float(aspect * x), float(diagonal / 2.0), cam.lensElements.back().y);
        const uint32_t first = uint32_t(out.images.size()), n = uint32_t(cam.lensElements.size());
        for (const glm::vec4& e : cam.lensElements) out.images.insert(out.images.end(), {e.x, e.y, e.z, e.w});
        for (const glm::vec4& b : cam.exitPupilBounds) out.images.insert(out.images.end(), {b.x, b.y, b.z, b.w});
        out.camera.lensSystem = glm::uvec4(first, n, first + 4u * n, uint32_t(cam.exitPupilBounds.size()));
    }
    out.timeMin = std::min(cam.shutterOpen, cam.shutterClose);
    out.timeMax = std::max(cam.shutterOpen, cam.shutterClose);
    if (cam.cameraToWorld.animated()) {
        out.timeMin = std::min(out.timeMin, cam.cameraToWorld.startTime);
        out.timeMax = std::max(out.timeMax, cam.cameraToWorld.endTime);
    }

    for (size_t i = 0; i < scene.shapes.size(); ++i) {
        const Shape& s = scene.shapes[i];
        if (s.material < 0 || size_t(s.material) >= out.materials.size())
            throw Error(s.where + ": material index " + std::to_string(s.material) + " out of range");
        shader::GpuInstance g{};
        g.motion = toGpuMotion(s.objectToWorld);
        if (s.objectToWorld.animated()) {
            out.timeMin = std::min(out.timeMin, s.objectToWorld.startTime);
            out.timeMax = std::max(out.timeMax, s.objectToWorld.endTime);
        }
        uint32_t firstTri = uint32_t(out.triangles.size());
        Box obj;
        if (s.kind == ShapeKind::Sphere) {
            const float zlo = std::max(s.zmin, -s.radius), zhi = std::min(s.zmax, s.radius);
            if (!(zlo < zhi) || !(s.phimaxTurns > 0.0f && s.phimaxTurns <= 1.0f))
                throw Error(s.where + ": a sphere needs zmin < zmax within its radius and phimax in (0, 360]");
            g.geom = glm::uvec4(TR_SHAPE_SPHERE, TR_NONE, glm::floatBitsToUint(zlo), glm::floatBitsToUint(zhi));
            obj.lo = glm::vec3(-s.radius, -s.radius, zlo);
            obj.hi = glm::vec3(s.radius, s.radius, zhi);
        } else if (s.kind == ShapeKind::Cylinder) {
            if (!(s.zmin < s.zmax) || !std::isfinite(s.zmin) || !std::isfinite(s.zmax) ||
                !(s.phimaxTurns > 0.0f && s.phimaxTurns <= 1.0f))
                throw Error(s.where + ": a cylinder needs zmin < zmax and phimax in (0, 360]");
            g.geom = glm::uvec4(TR_SHAPE_CYLINDER, TR_NONE, glm::floatBitsToUint(s.zmin), glm::floatBitsToUint(s.zmax));
            obj.lo = glm::vec3(-s.radius, -s.radius, s.zmin);
            obj.hi = glm::vec3(s.radius, s.radius, s.zmax);
        } else if (s.kind == ShapeKind::Disk) {
            if (!(s.innerRadius >= 0.0f && s.innerRadius < s.radius) || !(s.phimaxTurns > 0.0f && s.phimaxTurns <= 1.0f))
                throw Error(s.where + ": a disk needs 0 <= innerradius < radius and phimax in (0, 360]");
            g.geom = glm::uvec4(TR_SHAPE_DISK, TR_NONE, glm::floatBitsToUint(s.height), glm::floatBitsToUint(s.innerRadius));
            obj.lo = glm::vec3(-s.radius, -s.radius, s.height);
            obj.hi = glm::vec3(s.radius, s.radius, s.height);
        } else {
            const TriangleMesh& mesh = s.mesh;
            BvhBuild bvh = buildTriangleBvh(mesh.positions, mesh.triangles);
            uint32_t nodeBase = uint32_t(out.nodes.size());
            for (shader::GpuBvhNode n : bvh.nodes) {
                if (n.meta.y == 0u) n.meta.x += nodeBase;
                else n.meta.x += firstTri;
                out.nodes.push_back(n);
            }
            out.triangleSlot.resize(firstTri + mesh.triangles.size());
            // The mesh's shading normals, 3 floats a vertex, in kdarImages.
            uint32_t normalBase = TR_NONE;
            if (!mesh.normals.empty()) {
                if (mesh.normals.size() != mesh.positions.size())
                    throw Error(s.where + ": " + std::to_string(mesh.normals.size()) + " shading normals for " +
                                std::to_string(mesh.positions.size()) + " vertices");
                if (out.images.size() + 3 * mesh.normals.size() >= size_t(UINT32_MAX))
                    throw Error(s.where + ": the scene's shading normals exceed 2^32 floats");
                normalBase = uint32_t(out.images.size());
                for (const glm::vec3& n : mesh.normals)
                    out.images.insert(out.images.end(), {noDenormal(n.x), noDenormal(n.y), noDenormal(n.z)});
            }
            auto normalAt = [&](uint32_t v) { return normalBase == TR_NONE ? TR_NONE : normalBase + 3u * v; };
            for (uint32_t k = 0; k < bvh.order.size(); ++k) {
                const glm::uvec3& t = mesh.triangles[bvh.order[k]];
                glm::vec3 p0 = mesh.positions[t.x], p1 = mesh.positions[t.y], p2 = mesh.positions[t.z];
                shader::GpuTriangle tri{};
                tri.p0 = glm::vec4(p0, 0.0f);
                tri.e1 = glm::vec4(p1 - p0, 0.0f);
                tri.e2 = glm::vec4(p2 - p0, 0.0f);
                // A triangle of zero area (repeated vertices, collinear ones) is
                // stored with zero edges: Moller-Trumbore's det is then exactly 0
                // and the triangle is never hit. With its edges as they are, det
                // was rounding noise (parallel edges, det ~ 1e-8) and rays along
                // the line hit it.
                if (shader::trCross(glm::vec3(tri.e1), glm::vec3(tri.e2)) == glm::vec3(0.0f))
                    tri.e1 = tri.e2 = glm::vec4(0.0f);
                tri.id = glm::uvec4(bvh.order[k], normalAt(t.x), normalAt(t.y), normalAt(t.z));
                // pbrt's default texture coordinates where the mesh has none.
                glm::vec2 uv0(0.0f, 0.0f), uv1(1.0f, 0.0f), uv2(1.0f, 1.0f);
                if (!mesh.uv.empty()) uv0 = mesh.uv[t.x], uv1 = mesh.uv[t.y], uv2 = mesh.uv[t.z];
                tri.uv01 = glm::vec4(uv0, uv1);
                tri.uv2 = glm::vec4(uv2, 0.0f, 0.0f);
                out.triangleSlot[firstTri + bvh.order[k]] = firstTri + k;
                out.triangles.push_back(tri);
                obj.add(p0);
                obj.add(p1);
                obj.add(p2);
            }
            g.geom = glm::uvec4(TR_SHAPE_TRIANGLES, bvh.nodes.empty() ? TR_NONE : nodeBase, firstTri,
                                uint32_t(mesh.triangles.size()));
            if (mesh.triangles.empty()) obj.lo = obj.hi = glm::vec3(0.0f);
        }
        float farthest = 0.0f;
        Box world = worldBoundOverMotion(g.motion, obj.lo, obj.hi, farthest);
        extent = std::max(extent, farthest);
        const bool analytic = s.kind != ShapeKind::Triangles;
        g.boundsLo = glm::vec4(world.lo, analytic ? s.radius : 0.0f);
        g.boundsHi = glm::vec4(world.hi, analytic ? s.phimaxTurns : 0.0f);
        g.emission = glm::vec4(s.emission, s.twoSided ? 1.0f : 0.0f);
        g.shade = glm::uvec4(uint32_t(s.material), TR_NONE, s.reverseOrientation ? 1u : 0u, alphaPrograms[i]);

        if (s.isAreaLight()) {
            shader::GpuAreaLight al{};
            bool usable = false;
            if (analytic) {
                al.info = glm::uvec4(uint32_t(i), 0u, 0u, 0u);
                usable = s.radius > 0.0f;
            } else {
                uint32_t cdfFirst = uint32_t(out.lightCdf.size());
                double total = 0.0;
                std::vector<double> cum;
                for (uint32_t k = 0; k < s.mesh.triangles.size(); ++k) {
                    const shader::GpuTriangle& tri = out.triangles[firstTri + k];
                    glm::dvec3 c = glm::cross(glm::dvec3(glm::vec3(tri.e1)), glm::dvec3(glm::vec3(tri.e2)));
                    total += 0.5 * glm::length(c);
                    cum.push_back(total);
                }
                if (total > 0.0) {
                    for (size_t k = 0; k < cum.size(); ++k)
                        out.lightCdf.push_back(k + 1 == cum.size() ? 1.0f : float(cum[k] / total));
                    al.info = glm::uvec4(uint32_t(i), cdfFirst, uint32_t(cum.size()), 0u);
                    usable = true;
                }
            }
            if (usable) {
                g.shade.y = uint32_t(out.areaLights.size());
                out.areaLights.push_back(al);
            }
        }
        out.instances.push_back(g);
    }

    glm::vec3 env(0.0f);
    bool hasEnv = false;
    for (const Light& l : scene.lights) {
        shader::GpuLight g{};
        g.radiance = glm::vec4(l.radiance, 0.0f);
        switch (l.kind) {
            case LightKind::Point:
                g.kind = glm::uvec4(TR_LIGHT_POINT, 0u, 0u, 0u);
                g.vec = glm::vec4(l.position, 0.0f);
                break;
            case LightKind::Spot: {  // scene_abi.h: 14 floats in kdarImages at kind.y
                g.kind = glm::uvec4(TR_LIGHT_SPOT, uint32_t(out.images.size()), 0u, 0u);
                g.vec = glm::vec4(l.position, 0.0f);
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c) out.images.push_back(l.spotFromWorld[c][r]);  // rows (glm: columns)
                for (int c = 0; c < 3; ++c) out.images.push_back(l.spotAxis[c]);
                out.images.push_back(l.cosFalloffEnd);
                out.images.push_back(l.cosFalloffStart);
                break;
            }
            case LightKind::Distant: {
                float len = glm::length(l.direction);
                if (!(len > 0.0f)) throw Error(l.where + ": distant light with a zero direction");
                g.kind = glm::uvec4(TR_LIGHT_DISTANT, 0u, 0u, 0u);
                g.vec = glm::vec4(-l.direction / len, 0.0f);
                break;
            }
            case LightKind::Infinite:
                g.kind = glm::uvec4(TR_LIGHT_INFINITE, 0u, 0u, 0u);
                env += l.radiance;
                hasEnv = true;
                break;
            case LightKind::ImageInfinite:
                g = appendEnvironmentMap(l, out.images);
                hasEnv = true;
                break;
            case LightKind::Goniometric: g = appendGoniometricLight(l, out.images); break;
            case LightKind::Projection: g = appendProjectionLight(l, out.images); break;
        }
        out.lights.push_back(g);
    }
    out.info.counts = glm::uvec4(uint32_t(out.instances.size()), uint32_t(out.lights.size()),
                                 uint32_t(out.areaLights.size()), seed);
    out.info.env = glm::vec4(env, hasEnv ? 1.0f : 0.0f);
    for (const Light& l : scene.lights)
        if (l.kind == LightKind::Point || l.kind == LightKind::Spot || l.kind == LightKind::Goniometric ||
            l.kind == LightKind::Projection)
            grow(l.position);
    grow(glm::vec3(cam.cameraToWorld.start[3]));
    grow(glm::vec3(cam.cameraToWorld.end[3]));
    out.info.scale = glm::vec4(extent > 0.0f && extent < 1.0f ? extent : 1.0f, scene.film.maxComponentValue, 0.0f, 0.0f);
    out.info.path = glm::uvec4(uint32_t(scene.maxDepth), 0u, 0u, 0u);

    const Dim order[7] = {Dim::X, Dim::Y, Dim::Time, Dim::LensU, Dim::LensV, Dim::LightS, Dim::LightT};
    for (int k = 0; k < 7; ++k) out.dimIndex[k] = space.indexOf(order[k]);
    out.D = space.D();
    // Keep every buffer non-empty so that it can be bound as an SSBO.
    if (out.nodes.empty()) out.nodes.push_back(shader::GpuBvhNode{});
    if (out.triangles.empty()) out.triangles.push_back(shader::GpuTriangle{});
    if (out.lights.empty()) out.lights.push_back(shader::GpuLight{});
    if (out.areaLights.empty()) out.areaLights.push_back(shader::GpuAreaLight{});
    if (out.lightCdf.empty()) out.lightCdf.push_back(1.0f);
    // The textures' texels follow the environment maps in kdarImages.
    if (out.images.size() + texels.size() > size_t(UINT32_MAX))
        throw Error("the scene's environment maps and textures exceed 2^32 floats");
    for (shader::GpuTexOp& op : out.texOps)
        if (readsTexels(op)) op.image.x += std::uint32_t(out.images.size());
    out.images.insert(out.images.end(), texels.begin(), texels.end());
    if (out.texOps.empty()) out.texOps.push_back(shader::GpuTexOp{});
    if (out.instances.empty()) out.instances.push_back(shader::GpuInstance{});  // counts.x stays 0
    return out;
}

}  // namespace kdar
