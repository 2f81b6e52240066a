// tracer_normals_test.cpp — shading normals (pbrt-v4's "normal N", PLY
// nx ny nz, the limit normals of loopsubdiv) in
// shaders/tracer/shading.h, against closed forms:
//   - a flat diffuse quad whose vertex normals all lean by θ returns
//     R·E·cos θ/π of a distant light along its geometric normal;
//   - normals (k·x, 0, 1) across the quad (barycentric interpolation is exact
//     for an affine field) give the image mean asinh(1) · R·E/π over the
//     visible x ∈ [−d, d] (k = 1/d);
//   - the emitting side follows the normals (pbrt's FaceForward of the
//     geometric normal toward the shading one), for what the camera sees and
//     for the light's own sampling, and ReverseOrientation flips them.
// Every render runs with both tracers (the shared tracer is what Vulkan runs).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "green_mean.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"

namespace kdar {
namespace {

const TracerKind kTracers[] = {TracerKind::Shared, TracerKind::Embree};
const char* name(TracerKind t) { return t == TracerKind::Shared ? "shared" : "embree"; }

// A camera 1 above the origin looking down −z with a 20° field of view: the
// plane z = 0 is seen over x, y ∈ [−d, d], d = tan 10°, and every view
// direction stays within 15° of the axis, so none falls below a shading normal
// leaning by up to 60° (where pbrt's BSDFs, and kdar's, return 0 for light
// from above). A distant light of L = π shines along −z, so a diffuse R = 0.5
// surface facing it returns 0.5·cos.
const double kHalfWidth = std::tan(10.0 * 3.14159265358979323846 / 180.0);
std::string lookDownScene(const std::string& normals, const std::string& extra = "") {
    return "LookAt 0 0 1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 20\n"
           "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
           "LightSource \"distant\" \"point3 from\" [0 0 1] \"point3 to\" [0 0 0] \"rgb L\" [3.14159265 3.14159265 "
           "3.14159265]\n" +
           extra + "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
                   "Shape \"trianglemesh\" \"point3 P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0] \"integer indices\" [0 1 2 0 2 3] " +
           normals + "\n";
}

TEST(TracerNormals, ALeaningShadingNormalScalesDiffuseLightByItsCosine) {
    // θ = 60°: cos θ = 0.5, so 0.25 where the geometric normal alone gives 0.5.
    const std::string lean = "\"normal N\" [0.8660254 0 0.5  0.8660254 0 0.5  0.8660254 0 0.5  0.8660254 0 0.5]";
    for (TracerKind tracer : kTracers) {
        const test::Mean flat = test::greenMean(lookDownScene(""), "flat.pbrt", 4, tracer, 1);
        const test::Mean leaning = test::greenMean(lookDownScene(lean), "lean.pbrt", 4, tracer, 1);
        EXPECT_NEAR(flat.value, 0.5, 1e-5) << name(tracer);
        EXPECT_NEAR(leaning.value, 0.25, 1e-5) << name(tracer);
    }
}

TEST(TracerNormals, InterpolatedNormalsGiveTheClosedFormImageMean) {
    // N = (±2k, 0, 1) at x = ±2 interpolates to (kx, 0, 1): cos = 1/√(1 + k²x²),
    // whose mean over the visible x ∈ [−d, d] is asinh(kd)/(kd) = asinh(1) for k = 1/d.
    const std::string kx = std::to_string(2.0 / kHalfWidth);
    const std::string field =
        "\"normal N\" [-" + kx + " 0 1  " + kx + " 0 1  " + kx + " 0 1  -" + kx + " 0 1]";
    const double truth = 0.5 * std::asinh(1.0);
    for (TracerKind tracer : kTracers) {
        const test::Mean m = test::greenMean(lookDownScene(field), "field.pbrt", 64, tracer, 3);
        EXPECT_NEAR(m.value, truth, 4.0 * m.standardError + 1e-4) << name(tracer) << " ± " << m.standardError;
        EXPECT_GT(std::abs(m.value - 0.5), 20.0 * m.standardError) << "indistinguishable from no normals";
    }
}

// A one-sided emitter at z = 0 wound to face −z (away from the camera).
std::string backFacingEmitter(const std::string& normals, bool reverse) {
    return std::string("LookAt 0 0 1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
                       "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n") +
           (reverse ? "ReverseOrientation\n" : "") +
           "AreaLightSource \"diffuse\" \"rgb L\" [2 2 2]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0] \"integer indices\" [0 2 1 0 3 2] " +
           normals + "\n";
}

TEST(TracerNormals, AnEmitterShinesOnTheSideOfItsShadingNormals) {
    const std::string up = "\"normal N\" [0 0 1  0 0 1  0 0 1  0 0 1]";
    for (TracerKind tracer : kTracers) {
        EXPECT_EQ(test::greenMean(backFacingEmitter("", false), "e.pbrt", 2, tracer, 1).value, 0.0) << name(tracer);
        EXPECT_NEAR(test::greenMean(backFacingEmitter(up, false), "e.pbrt", 2, tracer, 1).value, 2.0, 1e-6)
            << name(tracer) << ": pbrt turns the geometric normal toward N";
        EXPECT_EQ(test::greenMean(backFacingEmitter(up, true), "e.pbrt", 2, tracer, 1).value, 0.0)
            << name(tracer) << ": ReverseOrientation flips N";
    }
}

// A diffuse floor lit by a small one-sided quad light at z = 1 above it; the
// camera at z = 0.5 looks down. `winding`: the light's indices; `normals`: its N.
std::string litFloor(const std::string& winding, const std::string& normals) {
    return "LookAt 0 0 0.5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
           "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
           "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-0.3 -0.3 1  0.3 -0.3 1  0.3 0.3 1  -0.3 0.3 1] "
           "\"integer indices\" " +
           winding + " " + normals +
           "\nAttributeEnd\nMaterial \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-3 -3 0  3 -3 0  3 3 0  -3 3 0] \"integer indices\" [0 1 2 0 2 3]\n";
}

TEST(TracerNormals, ALightsSampledSideFollowsItsShadingNormals) {
    const std::string facingUp = "[0 1 2 0 2 3]", facingDown = "[0 2 1 0 3 2]";
    const std::string down = "\"normal N\" [0 0 -1  0 0 -1  0 0 -1  0 0 -1]";
    for (TracerKind tracer : kTracers) {
        // Wound upward without normals: the floor gets nothing.
        EXPECT_EQ(test::greenMean(litFloor(facingUp, ""), "l.pbrt", 16, tracer, 5).value, 0.0) << name(tracer);
        // Wound upward with normals pointing down: lit as a downward-wound light.
        const test::Mean byNormals = test::greenMean(litFloor(facingUp, down), "l.pbrt", 16, tracer, 5);
        const test::Mean byWinding = test::greenMean(litFloor(facingDown, ""), "l.pbrt", 16, tracer, 7);
        EXPECT_GT(byWinding.value, 0.05) << name(tracer);
        EXPECT_NEAR(byNormals.value, byWinding.value,
                    5.0 * std::hypot(byNormals.standardError, byWinding.standardError))
            << name(tracer);
    }
}

TEST(TracerNormals, PlyVertexNormalsAreReadAndRendered) {
    test::TempDir dir;
    {
        std::ofstream ply(dir.file("quad.ply"));
        ply << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\nelement face 2\n"
               "property list uchar int vertex_indices\nend_header\n"
               "-2 -2 0 0.8660254 0 0.5\n2 -2 0 0.8660254 0 0.5\n2 2 0 0.8660254 0 0.5\n-2 2 0 0.8660254 0 0.5\n"
               "3 0 1 2\n3 0 2 3\n";
    }
    std::string text = lookDownScene("");
    text = text.substr(0, text.find("Shape")) + "Shape \"plymesh\" \"string filename\" \"quad.ply\"\n";
    const Scene scene = parseSceneString(text, dir.file("scene.pbrt"));
    ASSERT_EQ(scene.shapes.size(), 1u);
    ASSERT_EQ(scene.shapes[0].mesh.normals.size(), 4u);
    EXPECT_FLOAT_EQ(scene.shapes[0].mesh.normals[2].x, 0.8660254f);
    EXPECT_FLOAT_EQ(scene.shapes[0].mesh.normals[2].z, 0.5f);
    for (TracerKind tracer : kTracers)
        EXPECT_NEAR(test::greenMean(text, dir.file("scene.pbrt"), 4, tracer, 1).value, 0.25, 1e-5) << name(tracer);
}

}  // namespace
}  // namespace kdar
