// camera_spherical_test.cpp — pbrt-v4's spherical camera (label cpu): every
// direction from the camera's origin, the film mapped by the equal-area square
// (pbrt's default "mapping") or equirectangularly, then pbrt's y/z swap.
//
// Checked against closed forms that do not use kdar's mapping code: an
// emitting sphere of radius R at distance D subtends a cap of half-angle
// α = asin(R/D). With the equal-area map the image's lit share is the cap's
// share of the sphere, (1 − cos α)/2, wherever the sphere is. With the
// equirectangular map, a cap about the camera's +y (the map's pole: θ from +y,
// rows top to bottom) is the top α/π of the rows. The camera is the identity.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "kdar/render_space.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "scene_errors.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

constexpr int kW = 64, kH = 32;

std::string sceneText(const std::string& mapping, const std::string& at, float radius, const std::string& extra = "") {
    return "Camera \"spherical\" \"string mapping\" \"" + mapping + "\"" + extra +
           "\nFilm \"rgb\" \"integer xresolution\" " + std::to_string(kW) + " \"integer yresolution\" " +
           std::to_string(kH) +
           "\nWorldBegin\nAttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nTranslate " + at +
           "\nShape \"sphere\" \"float radius\" " + std::to_string(radius) + "\nAttributeEnd\n";
}

// The share of an n × n grid of points over the film (light dimensions at
// their middle) that sees the emitter, L = 1 there and 0 elsewhere.
double litShare(const Scene& scene, TracerKind tracer, int n) {
    const RenderSpace space = deriveRenderSpace(scene);
    auto f = makeSceneIntegrand(scene, space, tracer, kW, kH);
    std::vector<float> pts(std::size_t(space.D()) * std::size_t(n), 0.5f);
    std::vector<SampleValue> v(static_cast<std::size_t>(n));
    double lit = 0.0;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            pts[std::size_t(i) * space.D() + 0] = (float(i) + 0.5f) / float(n);
            pts[std::size_t(i) * space.D() + 1] = (float(j) + 0.5f) / float(n);
        }
        f->evaluate(pts.data(), std::size_t(n), v.data());
        for (const SampleValue& s : v) lit += s.rgb[0];
    }
    return lit / (double(n) * n);
}

TEST(CameraSpherical, TheEqualAreaMapGivesEachDirectionItsShareOfTheImage) {
    const double alpha = std::asin(0.25);  // R = 2.5 at D = 10
    const double cap = (1.0 - std::cos(alpha)) / 2.0;
    // Ahead, behind, up and to a side: the share is the cap's wherever it is.
    for (const char* at : {"0 0 10", "0 0 -10", "0 10 0", "-6 0 8"}) {
        SCOPED_TRACE(at);
        const Scene s = parseSceneString(sceneText("equalarea", at, 2.5f), "s.pbrt");
        EXPECT_TRUE(s.approximations.empty());
        for (TracerKind t : {TracerKind::Shared, TracerKind::Embree})
            EXPECT_NEAR(litShare(s, t, 512), cap, 0.02 * cap) << (t == TracerKind::Shared ? "shared" : "embree");
    }
    // pbrt's default mapping is the equal-area one.
    const Scene d = parseSceneString(
        "Camera \"spherical\"\nFilm \"rgb\" \"integer xresolution\" 64 \"integer yresolution\" 32\nWorldBegin\n"
        "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nTranslate 0 0 10\nShape \"sphere\" \"float radius\" 2.5\nAttributeEnd\n",
        "d.pbrt");
    EXPECT_NEAR(litShare(d, TracerKind::Shared, 512), cap, 0.02 * cap);
}

TEST(CameraSpherical, TheEquirectangularMapsRowsAreTheAngleFromTheCamerasUp) {
    for (float r : {2.5f, 7.0f}) {
        const double alpha = std::asin(double(r) / 10.0);
        const Scene s = parseSceneString(sceneText("equirectangular", "0 10 0", r), "s.pbrt");
        EXPECT_NEAR(litShare(s, TracerKind::Shared, 512), alpha / M_PI, 0.01 * alpha / M_PI) << "R " << r;
        // Below the camera: the bottom rows, the same share.
        const Scene b = parseSceneString(sceneText("equirectangular", "0 -10 0", r), "b.pbrt");
        EXPECT_NEAR(litShare(b, TracerKind::Embree, 512), alpha / M_PI, 0.01 * alpha / M_PI) << "R " << r;
    }
}

// The projection (the velocity AOV's) inverts the ray: an emitter moving
// sideways by dx at distance z has a screen velocity of its angle dx/z over
// the map's angle per pixel, the same at every distance.
TEST(CameraSpherical, ScreenVelocityIsTheAngleMovedOverTheMapsPixelAngle) {
    for (float z : {5.0f, 500.0f}) {
        SCOPED_TRACE("z " + std::to_string(z));
        const float dx = 0.02f * z, r = 0.1f * z;
        const std::string text = "Camera \"spherical\" \"string mapping\" \"equirectangular\"\n"
                                 "Film \"rgb\" \"integer xresolution\" 64 \"integer yresolution\" 32\n"
                                 "WorldBegin\nAttributeBegin\nActiveTransform StartTime\nTranslate 0 0 " +
                                 std::to_string(z) + "\nActiveTransform EndTime\nTranslate " + std::to_string(dx) +
                                 " 0 " + std::to_string(z) +
                                 "\nActiveTransform All\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n"
                                 "Shape \"sphere\" \"float radius\" " + std::to_string(r) + "\nAttributeEnd\n";
        const Scene moving = parseSceneString(text, "m.pbrt");
        const RenderSpace space = deriveRenderSpace(moving);
        ASSERT_TRUE(space.has(Dim::Time));
        auto f = makeSceneIntegrand(moving, space, TracerKind::Shared, kW, kH);
        // Camera +z is pbrt's pre-swap +y: θ = π/2, φ = π/2, film (0.25, 0.5).
        std::vector<float> pt(std::size_t(space.D()), 0.5f);
        pt[0] = 0.25f;
        pt[1] = 0.5f;
        SampleValue v;
        f->evaluate(pt.data(), 1, &v);
        ASSERT_GT(v.rgb[0], 0.0f) << "the film point does not see +z";
        // The hit point is the sphere's front, at z − r: it turns by dx/(z − r)
        // in φ (toward +x: φ falls), W/(2π) pixels a radian.
        const double expected = -double(dx) / double(z - r) / (2.0 * M_PI) * kW;
        EXPECT_NEAR(v.velocity[0], expected, 0.02 * std::fabs(expected));
        EXPECT_NEAR(v.velocity[1], 0.0f, 1e-3f);
        // The depth AOV of a spherical camera is the distance along the ray: at
        // mid-shutter the centre is dx/2 off the ray.
        const double half = 0.5 * double(dx);
        EXPECT_NEAR(v.depth, double(z) - std::sqrt(double(r) * r - half * half), 1e-5 * z);
    }
}

TEST(CameraSpherical, ParametersAsPbrtReadsThem) {
    // pbrt-v4 reads lensradius, focaldistance, frameaspectratio and screenwindow
    // for a spherical camera and ignores them: no lens dimensions, no record.
    const Scene s = parseSceneString(
        sceneText("equalarea", "0 0 10", 2.5f,
                  " \"float lensradius\" 0.5 \"float focaldistance\" 3 \"float frameaspectratio\" 2 "
                  "\"float screenwindow\" [-1 1 -1 1]"),
        "s.pbrt");
    EXPECT_FALSE(deriveRenderSpace(s).has(Dim::LensU));
    EXPECT_TRUE(s.approximations.empty());
    test::expectMentions(test::parseError("Camera \"spherical\" \"string mapping\" \"cube\"\nWorldBegin\n", "c.pbrt"),
                         {"c.pbrt:1:", "unknown mapping \"cube\"", "equalarea", "equirectangular"});
    test::expectMentions(test::parseError("Camera \"spherical\" \"float fov\" 45\nWorldBegin\n", "c.pbrt"),
                         {"c.pbrt:1:", "fov"});
    test::expectMentions(test::parseError("Camera \"fisheye\"\nWorldBegin\n", "c.pbrt"),
                         {"unsupported camera type \"fisheye\"", "\"spherical\""});
}

}  // namespace
}  // namespace kdar
