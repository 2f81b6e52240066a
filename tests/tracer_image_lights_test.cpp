// tracer_image_lights_test.cpp — pbrt-v4's goniometric and projection lights
// (label cpu) against closed forms written here from pbrt-v4's definitions.
//
// The camera sits at the origin looking along +z (fov 90: image point (x, y)
// sees the direction (2x − 1, 1 − 2y, 1)) at a diffuse wall z = 2 of
// reflectance 0.5; the light sits at the origin too, so wall point p gets
// E = I(p) · cos / |p|², cos = 2 / |p|, and reflects 0.5/π · E.
// - Goniometric: I(p) = I · image[texel of EqualAreaSphereToSquare(w)],
//   w = swap_yz(R⁻¹ p / |p|) (pbrt folds a y/z swap into the light's
//   transform; R the CTM), the image the mean of its channels, nearest texel.
// - Projection: w = flip_y(R⁻¹ p) (pbrt's Scale(1, −1, 1)), projected through
//   a pinhole: s = (w.x, w.y) / (w.z tan(fov/2)) on the screen [−a, a] × [−1, 1]
//   (aspect a = width / height ≥ 1), the nearest texel of ((s + (a, 1)) / (2a, 2)),
//   rows from the top; nothing outside the screen.
// Points within 1e-3 texel of a texel edge are skipped (float rounding may
// fall either side).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "kdar/image.h"
#include "kdar/render_space.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string sceneText(const std::string& light) {
    return "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
           "Film \"rgb\" \"integer xresolution\" 32 \"integer yresolution\" 32\nWorldBegin\n"
           "AttributeBegin\n" + light + "\nAttributeEnd\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-50 -50 2  50 -50 2  50 50 2  -50 50 2] \"integer indices\" [0 1 2 0 2 3]\n";
}

glm::dvec3 wallPoint(double x, double y) { return 2.0 * glm::dvec3(2.0 * x - 1.0, 1.0 - 2.0 * y, 1.0); }

glm::vec3 evaluate(const Integrand& f, double x, double y) {
    std::vector<float> pt(std::size_t(f.space().D()), 0.5f);
    pt[0] = float(x);
    pt[1] = float(y);
    SampleValue v;
    f.evaluate(pt.data(), 1, &v);
    return {v.rgb[0], v.rgb[1], v.rgb[2]};
}

// pbrt-v4's EqualAreaSphereToSquare (Clarberg 2008), in double.
glm::dvec2 equalAreaSphereToSquare(glm::dvec3 d) {
    const double x = std::abs(d.x), y = std::abs(d.y), z = std::abs(d.z);
    const double r = std::sqrt(std::max(1.0 - z, 0.0));
    const double a = std::max(x, y), b = a == 0.0 ? 0.0 : std::min(x, y) / a;
    double phi = std::atan(b) * 2.0 / kPi;
    if (x < y) phi = 1.0 - phi;
    double v = phi * r, u = r - v;
    if (d.z < 0.0) {
        std::swap(u, v);
        u = 1.0 - u;
        v = 1.0 - v;
    }
    u = std::copysign(u, d.x);
    v = std::copysign(v, d.y);
    return {(u + 1.0) * 0.5, (v + 1.0) * 0.5};
}

// Texel (i, j) of a w × h image at (u, v) ∈ [0, 1]², nearest; false near an edge.
bool texelAt(glm::dvec2 uv, int w, int h, int& i, int& j) {
    const double fx = uv.x * w, fy = uv.y * h;
    if (std::abs(fx - std::round(fx)) < 1e-3 || std::abs(fy - std::round(fy)) < 1e-3) return false;
    i = std::min(int(fx), w - 1);
    j = std::min(int(fy), h - 1);
    return true;
}

void writeImage(const std::string& path, int w, int h, const std::vector<float>& rgb) {
    Image img(w, h);
    img.rgb = rgb;
    writeExr(path, img);
}

// The inverse of a light's rotation R (Rotate deg about axis), as pbrt builds it.
glm::dmat3 inverseRotation(double deg, glm::dvec3 axis) {
    return glm::transpose(glm::dmat3(glm::rotate(glm::dmat4(1.0), deg * kPi / 180.0, glm::normalize(axis))));
}

struct Rotation {
    double deg;
    glm::dvec3 axis;
};
const Rotation kRotations[] = {{0.0, {0, 1, 0}}, {70.0, {1, 0, 0}}, {150.0, {0.3, 1, 0.2}}, {-100.0, {0, 1, 0}}};

std::string rotate(const Rotation& r) {
    return "Rotate " + std::to_string(r.deg) + " " + std::to_string(r.axis.x) + " " + std::to_string(r.axis.y) + " " +
           std::to_string(r.axis.z) + "\n";
}

TEST(TracerImageLights, GoniometricIntensityIsItsEqualAreaTexelInTheLightsFrame) {
    test::TempDir dir("kdar-gonio");
    constexpr int N = 8;
    std::vector<float> rgb(N * N * 3);
    for (int t = 0; t < N * N; ++t)  // distinct means (1 + t), unequal channels
        for (int c = 0; c < 3; ++c) rgb[size_t(t) * 3 + c] = float(1 + t) + float(c - 1) * 0.25f;
    writeImage(dir.file("g.exr"), N, N, rgb);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0.02, 0.98);
    for (const Rotation& rot : kRotations) {
        const Scene scene = parseSceneString(
            sceneText(rotate(rot) + "LightSource \"goniometric\" \"string filename\" \"g.exr\" \"rgb I\" [2 2 2]"),
            dir.file("g.pbrt"));
        ASSERT_EQ(scene.lights.at(0).kind, LightKind::Goniometric);
        const glm::dmat3 toLight = inverseRotation(rot.deg, rot.axis);
        for (TracerKind tracer : {TracerKind::Shared, TracerKind::Embree}) {
            auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), tracer, 32, 32);
            int checked = 0;
            std::vector<int> seen(N * N, 0);
            for (int k = 0; k < 400; ++k) {
                const double x = U(rng), y = U(rng);
                const glm::dvec3 p = wallPoint(x, y);
                const glm::dvec3 l = glm::normalize(toLight * p);
                int i, j;
                if (!texelAt(equalAreaSphereToSquare({l.x, l.z, l.y}), N, N, i, j)) continue;
                const double d2 = glm::dot(p, p), cosWall = 2.0 / std::sqrt(d2);
                const double want = 0.5 / kPi * 2.0 * double(1 + j * N + i) * cosWall / d2;
                const glm::vec3 got = evaluate(*f, x, y);
                ASSERT_NEAR(got.x, want, 1e-4 * want) << "rotation " << rot.deg << " at " << x << " " << y;
                EXPECT_EQ(got.x, got.z) << "the image's channel mean: grey";
                ++checked;
                seen[size_t(j * N + i)] = 1;
            }
            EXPECT_GT(checked, 350);
            int texels = 0;
            for (int s : seen) texels += s;
            EXPECT_GE(texels, 5) << "the wall sees several texels";
        }
    }
}

TEST(TracerImageLights, ProjectionLightIsItsImageThroughAPinholeTopRowUp) {
    test::TempDir dir("kdar-projection");
    constexpr int W = 4, H = 2;  // aspect 2: the screen [−2, 2] × [−1, 1]
    std::vector<float> rgb(W * H * 3);
    for (int t = 0; t < W * H; ++t)
        for (int c = 0; c < 3; ++c) rgb[size_t(t) * 3 + c] = float(1 + t) * (c == 0 ? 1.0f : 0.5f);
    writeImage(dir.file("p.exr"), W, H, rgb);
    const double tanHalf = std::tan(25.0 * kPi / 180.0);  // fov 50
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(0.02, 0.98);
    for (const Rotation& rot : {kRotations[0], Rotation{20.0, {0, 1, 0}}, Rotation{-15.0, {1, 0.5, 0}}}) {
        const Scene scene = parseSceneString(
            sceneText(rotate(rot) + "LightSource \"projection\" \"string filename\" \"p.exr\" \"float fov\" 50 "
                                    "\"float scale\" 3"),
            dir.file("p.pbrt"));
        const glm::dmat3 toLight = inverseRotation(rot.deg, rot.axis);
        for (TracerKind tracer : {TracerKind::Shared, TracerKind::Embree}) {
            auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), tracer, 32, 32);
            int lit = 0, dark = 0;
            std::vector<int> seen(W * H, 0);
            for (int k = 0; k < 400; ++k) {
                const double x = U(rng), y = U(rng);
                const glm::dvec3 p = wallPoint(x, y);
                glm::dvec3 l = toLight * p;
                l.y = -l.y;
                const double sx = l.x / (l.z * tanHalf), sy = l.y / (l.z * tanHalf);
                const glm::vec3 got = evaluate(*f, x, y);
                if (std::abs(std::abs(sx) - 2.0) < 1e-3 || std::abs(std::abs(sy) - 1.0) < 1e-3) continue;
                if (!(l.z > 0.0) || std::abs(sx) > 2.0 || std::abs(sy) > 1.0) {
                    EXPECT_EQ(got.x, 0.0f) << "outside the screen, at " << x << " " << y;
                    ++dark;
                    continue;
                }
                int i, j;
                if (!texelAt({(sx + 2.0) / 4.0, (sy + 1.0) / 2.0}, W, H, i, j)) continue;
                const double d2 = glm::dot(p, p), cosWall = 2.0 / std::sqrt(d2);
                const double want = 0.5 / kPi * 3.0 * double(1 + j * W + i) * cosWall / d2;
                ASSERT_NEAR(got.x, want, 1e-4 * want) << "rotation " << rot.deg << " at " << x << " " << y;
                ASSERT_NEAR(got.y, 0.5 * want, 1e-4 * want);
                ++lit;
                seen[size_t(j * W + i)] = 1;
            }
            EXPECT_GT(lit, 100);
            EXPECT_GT(dark, 20);
            int texels = 0;
            for (int s : seen) texels += s;
            if (rot.deg == 0.0) EXPECT_EQ(texels, W * H) << "every texel lands on the wall";
            else EXPECT_GE(texels, 4) << "rotated, part of the screen leaves the camera's view";
        }
    }
}

// "power": a goniometric light's power over the sphere, 4π · scale · mean(image);
// a projection light's over its frustum, scale · ∫ luminance(I) dω, which for
// a constant image is its luminance times the frustum's solid angle,
// 4 asin(sin α sin β) for half-angles tan α = a·tan(fov/2), tan β = tan(fov/2)
// (pbrt sums the integral over the image's pixel centres).
TEST(TracerImageLights, PowerSetsTheLuminousPower) {
    test::TempDir dir("kdar-light-power");
    writeImage(dir.file("c.exr"), 8, 8, std::vector<float>(8 * 8 * 3, 0.25f));
    writeImage(dir.file("r.exr"), 64, 32, std::vector<float>(64 * 32 * 3, 0.8f));
    const Scene g = parseSceneString(
        sceneText("LightSource \"goniometric\" \"string filename\" \"c.exr\" \"float power\" 100"), dir.file("g.pbrt"));
    const Scene p = parseSceneString(
        sceneText("LightSource \"projection\" \"string filename\" \"r.exr\" \"float fov\" 40 \"float power\" 100"),
        dir.file("p.pbrt"));
    const double cosWall = 1.0, d2 = 4.0;  // the image centre: the wall point (0, 0, 2)
    auto fg = makeSceneIntegrand(g, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    const double intensityG = evaluate(*fg, 0.5, 0.5).x / (0.5 / kPi * cosWall / d2);
    EXPECT_NEAR(intensityG * 4.0 * kPi, 100.0, 1e-3);
    auto fp = makeSceneIntegrand(p, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    const double intensityP = evaluate(*fp, 0.5, 0.5).x / (0.5 / kPi * cosWall / d2);
    const double t = std::tan(20.0 * kPi / 180.0);
    const double omega = 4.0 * std::asin(std::sin(std::atan(2.0 * t)) * std::sin(std::atan(t)));
    EXPECT_NEAR(intensityP * omega, 100.0, 0.1) << "the grey image's luminance is its value";
}

std::string loadError(const std::string& text, const std::string& path, bool flatten) {
    try {
        const Scene s = parseSceneString(text, path);
        if (flatten) (void)makeSceneIntegrand(s, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(TracerImageLights, BadImagesAndParametersAreErrorsNamingTheLight) {
    test::TempDir dir("kdar-light-errors");
    writeImage(dir.file("wide.exr"), 4, 2, std::vector<float>(24, 1.0f));
    std::vector<float> negative(12, 1.0f);
    negative[7] = -0.5f;
    writeImage(dir.file("neg.exr"), 2, 2, negative);
    const std::string at = dir.file("s.pbrt");
    auto expectIn = [](const std::string& msg, std::vector<std::string> parts) {
        for (const std::string& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << part << " not in: " << msg;
    };
    expectIn(loadError(sceneText("LightSource \"goniometric\" \"string filename\" \"wide.exr\""), at, true),
             {"s.pbrt:6", "LightSource \"goniometric\"", "4x2, not square"});
    expectIn(loadError(sceneText("LightSource \"projection\" \"string filename\" \"neg.exr\""), at, true),
             {"s.pbrt:6", "texel (0, 1) is -0.5", ">= 0"});
    expectIn(loadError(sceneText("LightSource \"projection\" \"float fov\" 30"), at, false),
             {"s.pbrt:6", "needs a \"string filename\""});
    expectIn(loadError(sceneText("LightSource \"projection\" \"string filename\" \"wide.exr\" \"float fov\" 180"), at,
                       false),
             {"fov must lie in (0, 180)"});
    expectIn(loadError(sceneText("LightSource \"goniometric\" \"string filename\" \"none.exr\""), at, false),
             {"s.pbrt:6", "cannot open"});
    expectIn(loadError(sceneText("LightSource \"goniometric\" \"string filename\" \"wide.jpg\""), at, false),
             {"OpenEXR (.exr) or PNG (.png)"});
    // Without a file pbrt-v4 warns and the light emits nothing: so does kdar, recorded.
    const Scene none = parseSceneString(sceneText("LightSource \"goniometric\""), at);
    ASSERT_FALSE(none.approximations.empty());
    EXPECT_NE(none.approximations[0].find("the light emits nothing"), std::string::npos) << none.approximations[0];
    auto f = makeSceneIntegrand(none, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    EXPECT_EQ(evaluate(*f, 0.5, 0.5).x, 0.0f);
}

}  // namespace
}  // namespace kdar
