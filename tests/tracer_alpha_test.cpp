// tracer_alpha_test.cpp — pbrt-v4's alpha (cut-out) masks (shaders/tracer/alpha.h,
// tested in bvh_traverse.h and in the Embree tracer's filters) against closed
// forms, on both tracers. A black shape in front of a sky of radiance L shows
// 0 where it is kept and L where it is masked out: a checkerboard alpha of 1
// and 0 cuts exact squares; a constant alpha a lets the fraction 1 − a of the
// camera rays through (a binomial mean); shadow rays are masked alike (a
// half-transparent occluder between a floor and a distant light passes
// (1 − a)² of the floor's light: once for the camera ray, once for the shadow
// ray, independent hashes); a masked sphere's nearer root gives way to its
// farther one (seen through a removed front half, its back half's inside).
#include "tracer/shader_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kdar/error.h"
#include "kdar/sampler.h"
#include "render_scene_text.h"
#include "scene_error_text.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

const TracerKind kTracers[] = {TracerKind::Shared, TracerKind::Embree};
const glm::vec3 kSky(0.25f, 0.5f, 1.0f);

RenderResult render(const std::string& text, int res, int spp, TracerKind tracer, std::uint32_t seed = 11) {
    return test::renderSceneText(text, "alpha.pbrt", res, res, spp, tracer, seed);
}

glm::vec3 pixel(const RenderResult& r, int x, int y) {
    const size_t p = (size_t(y) * r.image.width + x) * 3;
    return {r.image.rgb[p], r.image.rgb[p + 1], r.image.rgb[p + 2]};
}

// The camera at z = −1 looking +z (fov 90) sees exactly the quad [−1, 1]² at
// z = 0, whose (u, v) runs from (0, 0) at (−1, −1) (image bottom left) to (1, 1).
std::string quadScene(const std::string& shapeParams, int res) {
    return "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
           "Film \"rgb\" \"integer xresolution\" " + std::to_string(res) + " \"integer yresolution\" " +
           std::to_string(res) + "\nWorldBegin\nLightSource \"infinite\" \"rgb L\" [0.25 0.5 1]\n"
           "Texture \"checks\" \"float\" \"checkerboard\" \"float tex1\" 1 \"float tex2\" 0 \"float uscale\" 2 \"float vscale\" 2\n"
           "Material \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
           "\"integer indices\" [0 2 1 0 3 2] " + shapeParams + "\n";
}

TEST(TracerAlpha, ACheckerboardAlphaCutsExactSquaresOutOfAMesh) {
    for (TracerKind tracer : kTracers) {
        const RenderResult r = render(quadScene("\"texture alpha\" \"checks\"", 16), 16, 4, tracer);
        int holes = 0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                // u < 0.5 is the image's left half, v < 0.5 its bottom half: (floor(2u) + floor(2v)) even keeps (tex1 = 1).
                const bool kept = ((x < 8 ? 0 : 1) + (y >= 8 ? 0 : 1)) % 2 == 0;
                const glm::vec3 want = kept ? glm::vec3(0.0f) : kSky;
                EXPECT_EQ(pixel(r, x, y), want) << x << " " << y;
                holes += kept ? 0 : 1;
            }
        EXPECT_EQ(holes, 128);
        // Alpha 1 (a value, as pbrt's default) keeps the whole quad; 0 removes it.
        const RenderResult one = render(quadScene("\"float alpha\" 1", 16), 16, 1, tracer);
        const RenderResult zero = render(quadScene("\"float alpha\" 0", 16), 16, 1, tracer);
        EXPECT_EQ(pixel(one, 5, 5), glm::vec3(0.0f));
        EXPECT_EQ(pixel(zero, 5, 5), kSky);
    }
}

TEST(TracerAlpha, AConstantAlphaLetsItsComplementOfTheRaysThrough) {
    const double a = 0.3;
    for (TracerKind tracer : kTracers) {
        const RenderResult r = render(quadScene("\"float alpha\" 0.3", 16), 16, 64, tracer);
        double mean = 0.0;
        for (size_t p = 0; p < r.image.pixelCount(); ++p) mean += r.image.rgb[p * 3 + 2];
        mean /= double(r.image.pixelCount());
        const double n = 16.0 * 16.0 * 64.0, sigma = std::sqrt(a * (1.0 - a) / n);
        EXPECT_NEAR(mean, 1.0 - a, 4.0 * sigma) << "blue channel, sky 1";
    }
}

// A white floor at z = 0 seen by the camera at z = −1 through a black occluder
// at z = −0.5 of alpha a, lit by a distant light through the occluder too:
// (1 − a)² · cos θ / π on average.
TEST(TracerAlpha, ShadowRaysAreMaskedAsCameraRaysAre) {
    const double a = 0.4;
    const glm::dvec3 l = glm::normalize(glm::dvec3(0.2, 0.1, -1.0));
    const std::string scene =
        "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 60\n"
        "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n"
        "LightSource \"distant\" \"point3 from\" [0.2 0.1 -1] \"point3 to\" [0 0 0] \"rgb L\" [1 1 1]\n"
        "Material \"diffuse\" \"rgb reflectance\" [1 1 1]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-9 -9 0  9 -9 0  9 9 0  -9 9 0] \"integer indices\" [0 2 1 0 3 2]\n"
        "Material \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-9 -9 -0.5  9 -9 -0.5  9 9 -0.5  -9 9 -0.5] \"integer indices\" [0 2 1 0 3 2] "
        "\"float alpha\" 0.4\n";
    const double flat = -l.z / M_PI, want = (1.0 - a) * (1.0 - a) * flat;
    for (TracerKind tracer : kTracers) {
        const RenderResult r = render(scene, 16, 64, tracer);
        double mean = 0.0;
        for (size_t p = 0; p < r.image.pixelCount(); ++p) mean += r.image.rgb[p * 3 + 1];
        mean /= double(r.image.pixelCount());
        // Each sample is flat (both pass) or 0: a Bernoulli of p = (1 − a)².
        const double p = (1.0 - a) * (1.0 - a), n = 16.0 * 16.0 * 64.0, sigma = flat * std::sqrt(p * (1.0 - p) / n);
        EXPECT_NEAR(mean, want, 4.0 * sigma);
    }
}

// A black sphere whose half y < 0 (u = φ/2π ≥ ½) is masked out, seen along the
// y axis from either side: through the removed half the ray meets the other
// half's inside, so the centre is black from both sides; the edges show the sky.
TEST(TracerAlpha, AMaskedSpheresFartherRootIsSeenThroughItsNearerOne) {
    for (const char* from : {"0 -5 0", "0 5 0"}) {
        const std::string scene =
            std::string("LookAt ") + from + "  0 0 0  0 0 1\nCamera \"perspective\" \"float fov\" 30\n"
            "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n"
            "LightSource \"infinite\" \"rgb L\" [0.25 0.5 1]\n"
            "Texture \"half\" \"float\" \"checkerboard\" \"float tex1\" 1 \"float tex2\" 0 \"float uscale\" 2 \"float vscale\" 0\n"
            "Material \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
            "Shape \"sphere\" \"texture alpha\" \"half\"\n";
        for (TracerKind tracer : kTracers) {
            const RenderResult r = render(scene, 16, 4, tracer);
            EXPECT_EQ(pixel(r, 7, 7), glm::vec3(0.0f)) << from;
            EXPECT_EQ(pixel(r, 8, 8), glm::vec3(0.0f)) << from;
            EXPECT_EQ(pixel(r, 0, 0), kSky) << from;
        }
    }
    // Alpha 0 removes the sphere from both tracers' view entirely.
    for (TracerKind tracer : kTracers) {
        const RenderResult r = render("LookAt 0 -5 0  0 0 0  0 0 1\nCamera \"perspective\" \"float fov\" 30\n"
                                      "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\nWorldBegin\n"
                                      "LightSource \"infinite\" \"rgb L\" [0.25 0.5 1]\n"
                                      "Shape \"sphere\" \"float alpha\" 0\n",
                                      8, 2, tracer);
        EXPECT_EQ(pixel(r, 4, 4), kSky);
    }
}

std::string errorOf(const std::string& text) { return test::sceneErrorOf(text, "bad.pbrt"); }

// Irradiance at x (normal n) from a polygon of unit radiance: Lambert's formula,
// ½ |Σ θ_i (γ_i · n)| over the edges (θ_i the angle an edge subtends at x,
// γ_i the unit normal of the plane through x and the edge).
double polygonIrradiance(const std::vector<glm::dvec3>& poly, const glm::dvec3& x, const glm::dvec3& n) {
    double sum = 0.0;
    for (size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec3 a = glm::normalize(poly[i] - x), b = glm::normalize(poly[(i + 1) % poly.size()] - x);
        sum += std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * glm::dot(glm::normalize(glm::cross(a, b)), n);
    }
    return 0.5 * std::abs(sum);
}

// A unit-radiance square light at z = 1 over a floor of reflectance ½, its
// half x > 0 masked out by a checkerboard alpha: the floor at (0.2, 0.1, 0),
// under the masked half and seen by a 1-pixel orthographic camera from the side,
// is lit by the kept half alone, ½/π · E of Lambert's formula for the
// rectangle [−0.5, 0] × [−0.5, 0.5] (next-event estimation's points on the
// masked half emit nothing, as in pbrt-v4's DiffuseAreaLight).
TEST(TracerAlpha, AnAreaLightsMaskedPartCastsNoLight) {
    const glm::dvec3 x0(0.2, 0.1, 0.0), n(0.0, 0.0, 1.0);
    const double kept = 0.5 / M_PI * polygonIrradiance({{-0.5, -0.5, 1.0}, {0.0, -0.5, 1.0}, {0.0, 0.5, 1.0},
                                                        {-0.5, 0.5, 1.0}}, x0, n);
    const double whole = 0.5 / M_PI * polygonIrradiance({{-0.5, -0.5, 1.0}, {0.5, -0.5, 1.0}, {0.5, 0.5, 1.0},
                                                         {-0.5, 0.5, 1.0}}, x0, n);
    auto scene = [](const std::string& alpha) {
        return "LookAt 3.2 0.1 0.5  0.2 0.1 0  0 0 1\n"
               "Camera \"orthographic\" \"float screenwindow\" [-0.005 0.005 -0.005 0.005]\n"
               "Film \"rgb\" \"integer xresolution\" 1 \"integer yresolution\" 1\nWorldBegin\n"
               "Texture \"half\" \"float\" \"checkerboard\" \"float tex1\" 1 \"float tex2\" 0 \"float uscale\" 2 "
               "\"float vscale\" 1\n"
               "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
               "Shape \"trianglemesh\" \"point3 P\" [-9 -9 0  9 -9 0  9 9 0  -9 9 0] \"integer indices\" [0 1 2 0 2 3]\n"
               "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"bool twosided\" true\n"
               "Shape \"trianglemesh\" \"point3 P\" [-0.5 -0.5 1  0.5 -0.5 1  0.5 0.5 1  -0.5 0.5 1] "
               "\"point2 uv\" [0 0  1 0  1 1  0 1] \"integer indices\" [0 1 2 0 2 3] " + alpha + "\nAttributeEnd\n";
    };
    const int spp = 16384;
    for (TracerKind tracer : kTracers) {
        const RenderResult masked = render(scene("\"texture alpha\" \"half\""), 1, spp, tracer);
        const RenderResult full = render(scene(""), 1, spp, tracer);
        // A uniform point of the square: relative spread ~1.1 per sample with half of them 0.
        EXPECT_NEAR(masked.image.rgb[1], kept, 4.0 * 1.2 * kept / std::sqrt(double(spp))) << "the kept half";
        EXPECT_NEAR(full.image.rgb[1], whole, 4.0 * 0.6 * whole / std::sqrt(double(spp))) << "no mask";
        EXPECT_GT(whole, 2.0 * kept);  // the masked half is the nearer one
        // Alpha 0 everywhere: no light at all.
        EXPECT_EQ(render(scene("\"float alpha\" 0"), 1, 64, tracer).image.rgb[1], 0.0f);
    }
}

TEST(TracerAlpha, BadAlphasAreErrorsAtTheParameter) {
    const std::string w = "WorldBegin\n";
    EXPECT_NE(errorOf(w + "Texture \"c\" \"spectrum\" \"constant\" \"rgb value\" [1 1 1]\nShape \"sphere\" \"texture alpha\" \"c\"\n")
                  .find("bad.pbrt:3:"),
              std::string::npos);
    EXPECT_NE(errorOf(w + "Shape \"sphere\" \"texture alpha\" \"nothing\"\n").find("nothing"), std::string::npos);
    // At 1 and above no mask is made (pbrt-v4's rule); below, a constant.
    const Scene s = parseSceneString(w + "Shape \"sphere\" \"float alpha\" 1\nShape \"sphere\" \"float alpha\" 0.25\n", "ok.pbrt");
    ASSERT_EQ(s.shapes.size(), 2u);
    EXPECT_EQ(s.shapes[0].alphaTexture, -1);
    ASSERT_GE(s.shapes[1].alphaTexture, 0);
    EXPECT_EQ(s.textures[size_t(s.shapes[1].alphaTexture)].value.x, 0.25f);
}

}  // namespace
}  // namespace kdar
