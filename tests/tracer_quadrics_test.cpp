// tracer_quadrics_test.cpp — pbrt-v4's cylinder, disk and partial sphere, intersected exactly
// (shaders/tracer/intersect.h trRayCylinder, trRayDisk; normals, area
// sampling, its density and uv in shading.h), against closed forms:
//   - irradiance at the centre of an inward-emitting cylinder (radius R,
//     z in [−h, h], radiance L) on a patch facing +x, perpendicular to the
//     axis: E = 2L·(R·h/(R² + h²) + atan(h/R)) (integrate L·cos over the wall);
//     a diffuse patch of reflectance ρ returns ρ·E/π. phimax 180° (the half
//     y ≥ 0) leaves the quarter the patch sees: E/2. The same world cylinder
//     made by a non-uniform Scale gives E again (the area density's Jacobian);
//   - pbrt's (u, v) = (φ/phimax, (z − zmin)/(zmax − zmin)): a 2 × 2
//     checkerboard seen from the axis puts tex1 where φ and z are both in
//     their first halves;
//   - irradiance on the axis of a disk light (radius R, an annulus from ri,
//     distance d): E = πL·(R²/(R² + d²) − ri²/(ri² + d²)); phimax 90°: E/4;
//   - the disk's (u, v) = (φ/phimax, (R − r)/(R − ri)), by a checkerboard;
//   - irradiance at the centre of an inward-emitting partial sphere on a patch
//     facing +z: the cap z ≥ R·cos α gives E = πL·sin²α, a band the
//     difference of two caps, phimax 180° half of it;
//   - the partial sphere's v = (θ − θ(zmin))/(θ(zmax) − θ(zmin)), by a
//     checkerboard seen from the centre under a point light there (every
//     wall point at distance R and facing it: the pixel is ρ·I/(πR²));
//   - the shared tracer and Embree (user geometries) agree on 100k rays.
// Every render runs with both tracers (the shared tracer is what Vulkan runs).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "green_mean.h"
#include "kdar/sampler.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/embree_tracer.h"
#include "tracer/gpu_scene.h"
#include "tracer/scene_integrand.h"
#include "tracer/shared_tracer.h"

namespace kdar {
namespace {

const TracerKind kTracers[] = {TracerKind::Shared, TracerKind::Embree};
const char* name(TracerKind t) { return t == TracerKind::Shared ? "shared" : "embree"; }
const double kPi = 3.14159265358979323846;

// A scene (pbrt text) whose image mean has a closed form.
struct ClosedForm {
    const char* what;
    std::string scene;
    double truth;
};

// Each case's 16 × 16 image at 64 spp, with both tracers, within 4 standard
// errors (and 2e-4 of the truth for the polynomial atan and sin/cos), the
// error small enough to tell the cases apart.
void expectClosedForms(const std::vector<ClosedForm>& cases, std::uint32_t seed) {
    for (const ClosedForm& c : cases)
        for (TracerKind tracer : kTracers) {
            const test::Mean m = test::greenMean(c.scene, "quadric.pbrt", 64, tracer, seed);
            EXPECT_NEAR(m.value, c.truth, 4.0 * m.standardError + 2e-4 * c.truth)
                << c.what << " " << name(tracer) << " ± " << m.standardError;
            EXPECT_LT(m.standardError, 0.02 * c.truth) << c.what;
        }
}

// Camera 0.5 from a tiny diffuse patch (ρ = 0.5) at the origin facing +x, with
// a 4° field of view: the patch fills the image. The cylinder (`shape`) emits
// L = 1 inward (ReverseOrientation) and reflects nothing, so maxdepth 2 sees
// its light twice, by next-event estimation and by the BSDF's rays weighted
// by MIS (the ray–cylinder test and the light's density at what it hits).
std::string insideCylinder(const std::string& transform, const std::string& shape) {
    return "LookAt 0.5 0 0  0 0 0  0 0 1\nCamera \"perspective\" \"float fov\" 4\n"
           "Integrator \"path\" \"integer maxdepth\" 2\nWorldBegin\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [0 -0.1 -0.1  0 0.1 -0.1  0 0.1 0.1  0 -0.1 0.1] "
           "\"integer indices\" [0 1 2 0 2 3]\n"
           "AttributeBegin\n" + transform + "ReverseOrientation\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" + shape + "\nAttributeEnd\n";
}

double wallIrradiance(double R, double h) { return 2.0 * (R * h / (R * R + h * h) + std::atan(h / R)); }

TEST(TracerQuadrics, IrradianceInsideAnEmittingCylinderIsTheClosedForm) {
    const double R = 10.0, h = 7.0;
    const double full = 0.5 * wallIrradiance(R, h) / kPi;
    const std::string wall = "Shape \"cylinder\" \"float radius\" 10 \"float zmin\" -7 \"float zmax\" 7";
    expectClosedForms(
        {
            {"whole turn", insideCylinder("", wall), full},
            {"phimax 180", insideCylinder("", wall + " \"float phimax\" 180"), 0.5 * full},
            {"scaled in z",
             insideCylinder("Scale 1 1 2\n", "Shape \"cylinder\" \"float radius\" 10 \"float zmin\" -3.5 \"float zmax\" 3.5"),
             full},
            {"scaled in x y",
             insideCylinder("Scale 2 2 1\n", "Shape \"cylinder\" \"float radius\" 5 \"float zmin\" -7 \"float zmax\" 7"), full},
        },
        5);
    // The field of view is not mistaken for the answer: a shorter cylinder gives less.
    EXPECT_GT(full - 0.5 * wallIrradiance(R, 1.0) / kPi, 0.1 * full);
}

// From a point light on the axis, through a camera at the same point looking
// along +x (right = +y, up = +z, pbrt's LookAt): a cylinder with a
// checkerboard of 2 × 2 squares over (u, v).
TEST(TracerQuadrics, UvIsPbrtsAngleOverPhimaxAndHeight) {
    const std::string text =
        "LookAt 0 0 0  1 0 0  0 0 1\nCamera \"perspective\" \"float fov\" 60\n"
        "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
        "LightSource \"point\" \"point3 from\" [0 0 0] \"rgb I\" [1 1 1]\n"
        "Texture \"checks\" \"spectrum\" \"checkerboard\" \"float uscale\" 2 \"float vscale\" 2 "
        "\"rgb tex1\" [0.2 0.2 0.2] \"rgb tex2\" [0.8 0.8 0.8]\n"
        "Material \"diffuse\" \"texture reflectance\" \"checks\"\n"
        "Shape \"cylinder\" \"float radius\" 1 \"float zmin\" -2 \"float zmax\" 2 \"float phimax\" 120\n";
    const Scene scene = parseSceneString(text, "uv.pbrt");
    for (TracerKind tracer : kTracers) {
        SamplerSettings s;
        s.width = 32;
        s.height = 32;
        s.spp = 4;
        s.seed = 3;
        const RenderResult r = test::renderRandomScene(scene, s, tracer);
        // Quadrant means; the view (±30° about +x) sees φ in [0, 30°] on the
        // right (u < 1/4: tex1 below the middle, tex2 above) and φ < 0 on the
        // left, which phimax 120° leaves open (black).
        double q[2][2] = {{0, 0}, {0, 0}};  // [top][right]
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x)
                q[y < s.height / 2][x >= s.width / 2] += r.image.rgb[(size_t(y) * s.width + x) * 3 + 1];
        EXPECT_EQ(q[0][0], 0.0) << name(tracer) << ": φ < 0 is outside phimax";
        EXPECT_EQ(q[1][0], 0.0) << name(tracer);
        ASSERT_GT(q[0][1], 0.0) << name(tracer);
        EXPECT_NEAR(q[1][1] / q[0][1], 0.8 / 0.2, 0.1) << name(tracer) << ": tex2 above the middle (v > 1/2)";
    }
}

// A tiny diffuse patch (ρ = 0.5) at the origin facing +z, seen from 1 above
// with a 4° field of view; the disk (`shape`, at z = 2 after `transform`)
// emits L = 1 downward (ReverseOrientation) and reflects nothing (maxdepth 2,
// as insideCylinder).
std::string underDisk(const std::string& transform, const std::string& shape) {
    return "LookAt 0 0 1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 4\n"
           "Integrator \"path\" \"integer maxdepth\" 2\nWorldBegin\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-0.1 -0.1 0  0.1 -0.1 0  0.1 0.1 0  -0.1 0.1 0] "
           "\"integer indices\" [0 1 2 0 2 3]\n"
           "AttributeBegin\nTranslate 0 0 2\n" + transform +
           "ReverseOrientation\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" + shape + "\nAttributeEnd\n";
}

TEST(TracerQuadrics, IrradianceUnderADiskLightIsTheClosedForm) {
    auto E = [](double R, double ri, double d) { return kPi * (R * R / (R * R + d * d) - ri * ri / (ri * ri + d * d)); };
    expectClosedForms(
        {
            {"disk", underDisk("", "Shape \"disk\" \"float radius\" 3"), 0.5 * E(3, 0, 2) / kPi},
            {"annulus", underDisk("", "Shape \"disk\" \"float radius\" 3 \"float innerradius\" 1.5"),
             0.5 * E(3, 1.5, 2) / kPi},
            {"quarter annulus",
             underDisk("", "Shape \"disk\" \"float radius\" 3 \"float innerradius\" 1.5 \"float phimax\" 90"),
             0.25 * 0.5 * E(3, 1.5, 2) / kPi},
            {"height and scale", underDisk("Scale 3 3 1\n", "Shape \"disk\" \"float radius\" 1 \"float height\" 0"),
             0.5 * E(3, 0, 2) / kPi},
        },
        7);
}

// A disk at z = −1 seen from the origin straight down (up = +y after LookAt
// 0 0 0 → 0 0 −1 with up +y; only the mirror about the centre row is used), a checkerboard of 2 × 2 squares
// over (u, v), lit by a point light at the camera: u = φ/phimax puts the
// φ < 180° half (y > 0, the top) in u < 1/2; v = (R − r)/(R − ri) puts the
// outer ring (r > 1.5 of R = 2, ri = 1) in v < 1/2.
TEST(TracerQuadrics, DiskUvIsPbrtsAngleAndRadius) {
    const std::string text =
        "LookAt 0 0 0  0 0 -1  0 1 0\nCamera \"perspective\" \"float fov\" 100\n"
        "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
        "LightSource \"point\" \"point3 from\" [0 0 0] \"rgb I\" [1 1 1]\n"
        "Texture \"checks\" \"spectrum\" \"checkerboard\" \"float uscale\" 2 \"float vscale\" 2 "
        "\"rgb tex1\" [0.2 0.2 0.2] \"rgb tex2\" [0.8 0.8 0.8]\n"
        "Material \"diffuse\" \"texture reflectance\" \"checks\"\n"
        "Shape \"disk\" \"float radius\" 2 \"float innerradius\" 1 \"float height\" -1\n";
    const Scene scene = parseSceneString(text, "diskuv.pbrt");
    SamplerSettings s;
    s.width = 48;
    s.height = 48;
    s.spp = 16;  // the light's falloff across a pixel averages out
    s.seed = 2;
    for (TracerKind tracer : kTracers) {
        const RenderResult r = test::renderRandomScene(scene, s, tracer);
        // The ratio of two pixels mirrored about the image's centre row (y ↔ −y:
        // the same shading, u on the other side of 1/2) at radii inside and
        // outside r = 1.5. Pixel (x, y) looks along (tan 50°·(2x/W − 1), …, −1).
        auto at = [&](int x, int y) { return r.image.rgb[(size_t(y) * s.width + x) * 3 + 1]; };
        const double k = std::tan(50.0 * kPi / 180.0);
        int checked = 0;
        for (int y = 0; y < s.height / 2 - 1; ++y)
            for (int x = 0; x < s.width; ++x) {
                const double px = k * (2.0 * (x + 0.5) / s.width - 1.0), py = k * (1.0 - 2.0 * (y + 0.5) / s.height);
                const double rho = std::sqrt(px * px + py * py), margin = 2.5 * k / s.width;
                if (rho < 1.0 + margin || rho > 2.0 - margin || std::fabs(rho - 1.5) < margin || py < margin) continue;
                const double top = at(x, y), bottom = at(x, s.height - 1 - y);
                // top (φ < 180°, u < 1/2): tex1 in the outer ring (v < 1/2), tex2 in the inner one.
                const double expected = rho > 1.5 ? 0.2 / 0.8 : 0.8 / 0.2;
                ASSERT_GT(bottom, 0.0) << name(tracer) << " pixel " << x << " " << y;
                EXPECT_NEAR(top / bottom, expected, 0.05 * expected) << name(tracer) << " pixel " << x << " " << y;
                ++checked;
            }
        EXPECT_GT(checked, 100) << name(tracer);
    }
}

// The patch of underDisk at the centre of a sphere of radius 10 (`shape`)
// that emits L = 1 inward and reflects nothing.
std::string insideSphere(const std::string& shape) {
    return "LookAt 0 0 0.5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 4\n"
           "Integrator \"path\" \"integer maxdepth\" 2\nWorldBegin\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-0.1 -0.1 0  0.1 -0.1 0  0.1 0.1 0  -0.1 0.1 0] "
           "\"integer indices\" [0 1 2 0 2 3]\n"
           "AttributeBegin\nReverseOrientation\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" + shape + "\nAttributeEnd\n";
}

TEST(TracerQuadrics, IrradianceInsideAnEmittingPartialSphereIsTheClosedForm) {
    auto cap = [](double cosAlpha) { return kPi * (1.0 - cosAlpha * cosAlpha); };  // πL·sin²α
    const std::string sphere = "Shape \"sphere\" \"float radius\" 10 \"float zmin\" ";
    expectClosedForms(
        {
            {"hemisphere", insideSphere(sphere + "0"), 0.5 * cap(0.0) / kPi},
            {"cap", insideSphere(sphere + "5"), 0.5 * cap(0.5) / kPi},
            {"band", insideSphere(sphere + "5 \"float zmax\" 9"), 0.5 * (cap(0.5) - cap(0.9)) / kPi},
            {"half cap", insideSphere(sphere + "5 \"float phimax\" 180"), 0.5 * 0.5 * cap(0.5) / kPi},
        },
        9);
}

TEST(TracerQuadrics, PartialSphereUvIsPbrtsThetaBetweenItsCuts) {
    // The upper hemisphere (zmin 0): v = 1 − θ/45°·(1/2), so vscale 2 flips
    // the checker at θ = 45° from the pole: tex2 within, tex1 beyond.
    const std::string text =
        "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 120\n"
        "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
        "LightSource \"point\" \"point3 from\" [0 0 0] \"rgb I\" [3.14159265 3.14159265 3.14159265]\n"
        "Texture \"checks\" \"spectrum\" \"checkerboard\" \"float uscale\" 1 \"float vscale\" 2 "
        "\"rgb tex1\" [0.2 0.2 0.2] \"rgb tex2\" [0.8 0.8 0.8]\n"
        "Material \"diffuse\" \"texture reflectance\" \"checks\"\n"
        "Shape \"sphere\" \"float radius\" 1 \"float zmin\" 0\n";
    const Scene scene = parseSceneString(text, "capuv.pbrt");
    SamplerSettings s;
    s.width = 40;
    s.height = 40;
    s.spp = 1;
    s.seed = 4;
    for (TracerKind tracer : kTracers) {
        const RenderResult r = test::renderRandomScene(scene, s, tracer);
        const double k = std::tan(60.0 * kPi / 180.0);
        int inner = 0, outer = 0;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                const double px = k * (2.0 * (x + 0.5) / s.width - 1.0), py = k * (1.0 - 2.0 * (y + 0.5) / s.height);
                const double theta = std::atan(std::sqrt(px * px + py * py)) * 180.0 / kPi;
                if (std::fabs(theta - 45.0) < 3.0) continue;  // the pixel may straddle the edge
                const double v = r.image.rgb[(size_t(y) * s.width + x) * 3 + 1];
                EXPECT_NEAR(v, theta < 45.0 ? 0.8 : 0.2, 1e-4) << name(tracer) << " pixel " << x << " " << y;
                (theta < 45.0 ? inner : outer)++;
            }
        EXPECT_GT(inner, 100);
        EXPECT_GT(outer, 100);
    }
}

TEST(TracerQuadrics, SharedTracerAndEmbreeAgreeOnCylindersDisksAndPartialSpheres) {
    std::string text = "WorldBegin\n";
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> U(-1.0f, 1.0f);
    for (int k = 0; k < 40; ++k) {
        text += "AttributeBegin\nTranslate " + std::to_string(5 * U(rng)) + " " + std::to_string(5 * U(rng)) + " " +
                std::to_string(5 * U(rng)) + "\nRotate " + std::to_string(180 * U(rng)) + " " +
                std::to_string(U(rng)) + " " + std::to_string(U(rng)) + " 1\n";
        if (k % 3 == 0) text += "Scale 1 " + std::to_string(1.5f + U(rng)) + " 0.7\n";
        const std::string phimax = " \"float phimax\" " + std::to_string(k % 3 ? 360.0f : 200.0f + 150.0f * U(rng));
        if (k % 4 == 1)
            text += "Shape \"sphere\" \"float radius\" " + std::to_string(0.8f + 0.3f * U(rng)) + " \"float zmin\" " +
                    std::to_string(-0.5f + 0.3f * U(rng)) + " \"float zmax\" " + std::to_string(0.5f + 0.3f * U(rng)) +
                    phimax;
        else if (k % 4 == 3)
            text += "Shape \"disk\" \"float radius\" " + std::to_string(1.0f + 0.4f * U(rng)) + " \"float innerradius\" " +
                    std::to_string(0.3f + 0.3f * U(rng)) + " \"float height\" " + std::to_string(U(rng)) + phimax;
        else
            text += "Shape \"cylinder\" \"float radius\" " + std::to_string(0.6f + 0.4f * U(rng)) + " \"float zmin\" " +
                    std::to_string(-1.0f + 0.5f * U(rng)) + " \"float zmax\" " + std::to_string(1.0f + 0.5f * U(rng)) +
                    phimax;
        text += "\nAttributeEnd\n";
    }
    const Scene scene = parseSceneString(text, "cylinders.pbrt");
    GpuScene gpu = buildGpuScene(scene, makeRenderSpace(false, false, false), 64, 64);
    SharedTracer shared(gpu);
    EmbreeTracer embree(scene, gpu);
    int hits = 0, same = 0, sameT = 0, sameOcclusion = 0;
    const int rays = 100000;
    for (int i = 0; i < rays; ++i) {
        shader::TrRay r;
        r.o = glm::vec3(9.0f * U(rng), 9.0f * U(rng), 9.0f * U(rng));
        r.d = glm::normalize(glm::vec3(5.0f * U(rng), 5.0f * U(rng), 5.0f * U(rng)) - r.o);
        r.tmin = 0.0f;
        r.tmax = TR_INF_T;
        r.time = 0.0f;
        shader::TrHit hs, he;
        const bool bs = shared.closest(r, hs), be = embree.closest(r, he);
        hits += bs;
        if (bs == be && (!bs || hs.inst == he.inst)) {
            ++same;
            if (!bs || std::fabs(hs.t - he.t) <= 1e-4f * std::max(hs.t, 1e-2f)) ++sameT;
        }
        shader::TrRay sr = r;
        sr.tmax = bs ? hs.t * (i % 2 ? 0.5f : 1.5f) : 20.0f;
        sameOcclusion += shared.occluded(sr) == embree.occluded(sr);
    }
    EXPECT_GT(hits, rays / 3);
    EXPECT_GE(same, 0.9999 * rays);
    EXPECT_GE(sameT, 0.9999 * rays);
    EXPECT_GE(sameOcclusion, 0.9999 * rays);
}

}  // namespace
}  // namespace kdar
