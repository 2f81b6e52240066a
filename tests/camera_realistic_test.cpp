// camera_realistic_test.cpp — pbrt-v4's realistic camera (label cpu) against
// paraxial optics computed here, independently of kdar's ray tracing through
// the lens: ray-transfer matrices of a biconvex singlet with the aperture
// stop behind it, focused at distance D from the film.
//
// - Focus: the film distance s (stop to film) at which the paraxial image of
//   an axial point D in front of the film lies on the film (bisection).
// - Irradiance at the film's centre under a uniform sky L = 1: the stop is
//   the rear element, so the exit pupil is the stop itself, a disk of radius
//   r at distance s, and pbrt's estimate cos⁴θ · A / s² integrates to the
//   solid-angle-weighted ∫ cos θ dω = π sin²α, tan α = r / s.
// - Image position: an object point at height h in the focal plane images
//   at m · h, m the system matrix's A from object to film (negative: the
//   image is inverted; pbrt mirrors the film's x, so it appears on the side
//   where it is in the scene).
// - Sharpness: a small emitter in the focal plane images within about a
//   pixel; at half the distance it is blurred over several.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "kdar/error.h"
#include "kdar/render_space.h"
#include "kdar/sampler.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The lens (mm): R1 = 50, 5 of glass 1.5, R2 = −50, 5 of air, the stop (its
// diameter aperturediameter, at most 20), then the film.
constexpr double kR = 0.050, kT = 0.005, kN = 1.5, kGap = 0.005;
const char* kLensFile =
    "# a biconvex singlet and the stop behind it\n"
    "50   5  1.5 30\n"
    "-50  5  1   30\n"
    "0    40 0   20\n";

struct M2 {
    double a, b, c, d;
};
M2 mul(M2 x, M2 y) { return {x.a * y.a + x.b * y.c, x.a * y.b + x.b * y.d, x.c * y.a + x.d * y.c, x.c * y.b + x.d * y.d}; }
M2 travel(double t) { return {1.0, t, 0.0, 1.0}; }
M2 surface(double R, double n1, double n2) { return {1.0, 0.0, (n1 - n2) / (R * n2), n1 / n2}; }

// Object (D − lens length − s before the front vertex) to the film, s behind the stop.
M2 system(double D, double s) {
    const double before = D - (kT + kGap + s);
    M2 m = travel(before);
    m = mul(surface(kR, 1.0, kN), m);
    m = mul(travel(kT), m);
    m = mul(surface(-kR, kN, 1.0), m);
    m = mul(travel(kGap + s), m);
    return m;
}

double focusedFilmDistance(double D) {
    double lo = 0.02, hi = 0.2;  // B(s) changes sign between (f ≈ 49 mm)
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        if ((system(D, lo).b < 0.0) == (system(D, mid).b < 0.0)) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

std::string sceneText(double focus, double aperture, const std::string& world) {
    return "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" " +
           std::to_string(focus) + " \"float aperturediameter\" " + std::to_string(aperture) +
           "\nFilm \"rgb\" \"integer xresolution\" 64 \"integer yresolution\" 64 \"float diagonal\" 20\nWorldBegin\n" + world;
}

Scene load(const test::TempDir& dir, const std::string& text) {
    std::ofstream(dir.file("lens.dat")) << kLensFile;
    return parseSceneString(text, dir.file("s.pbrt"));
}

TEST(CameraRealistic, TheFilmCentreSeesTheStopsSolidAngle) {
    test::TempDir dir("kdar-realistic-e");
    for (double aperture : {4.0, 10.0, 20.0}) {
        const Scene scene = load(dir, sceneText(2.0, aperture, "LightSource \"infinite\" \"rgb L\" [1 1 1]\n"));
        const RenderSpace space = deriveRenderSpace(scene);
        ASSERT_TRUE(space.has(Dim::LensU));
        const int iu = space.indexOf(Dim::LensU), iv = space.indexOf(Dim::LensV);
        for (TracerKind tracer : {TracerKind::Shared, TracerKind::Embree}) {
            auto f = makeSceneIntegrand(scene, space, tracer, 64, 64);
            constexpr int G = 256;
            double sum = 0.0;
            std::vector<float> pt(size_t(space.D()), 0.5f);
            for (int j = 0; j < G; ++j)
                for (int i = 0; i < G; ++i) {
                    pt[size_t(iu)] = (float(i) + 0.5f) / G;
                    pt[size_t(iv)] = (float(j) + 0.5f) / G;
                    SampleValue v;
                    f->evaluate(pt.data(), 1, &v);
                    sum += v.rgb[1];
                }
            const double s = focusedFilmDistance(2.0), r = aperture / 2000.0;
            const double alpha = std::atan(r / s), want = kPi * std::sin(alpha) * std::sin(alpha);
            EXPECT_NEAR(sum / (G * G), want, 5e-3 * want) << "aperture " << aperture << " mm, film at " << s;
        }
    }
}

// The image of a small emitter: its centroid and RMS radius in pixels.
struct Spot {
    double x = 0.0, y = 0.0, rms = 0.0, total = 0.0;
};
Spot spotOf(const Scene& scene, int spp) {
    SamplerSettings s;
    s.width = 64;
    s.height = 64;
    s.spp = spp;
    s.seed = 3;
    const auto f = makeSceneIntegrand(scene, deriveRenderSpace(scene), TracerKind::Shared, 64, 64, s.seed);
    const RenderResult r = renderRandom(*f, s);
    Spot p;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const double v = r.image.rgb[(size_t(y) * 64 + x) * 3 + 1];
            p.total += v;
            p.x += v * (x + 0.5);
            p.y += v * (y + 0.5);
        }
    p.x /= p.total;
    p.y /= p.total;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const double v = r.image.rgb[(size_t(y) * 64 + x) * 3 + 1];
            p.rms += v * ((x + 0.5 - p.x) * (x + 0.5 - p.x) + (y + 0.5 - p.y) * (y + 0.5 - p.y));
        }
    p.rms = std::sqrt(p.rms / p.total);
    return p;
}

std::string emitterAt(double x, double y, double z) {
    return "AttributeBegin\nTranslate " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) +
           "\nAreaLightSource \"diffuse\" \"rgb L\" [50 50 50]\nShape \"sphere\" \"float radius\" 0.004\nAttributeEnd\n";
}

TEST(CameraRealistic, AFocusedPointImagesWhereParaxialOpticsPutsItAndSharply) {
    test::TempDir dir("kdar-realistic-m");
    const double D = 2.0, s = focusedFilmDistance(D);
    // Camera space has its origin at the film (pbrt's): the focal plane is z = D.
    const double m = system(D, s).a;  // image height per object height (negative: inverted)
    const double filmWidth = 0.020 / std::sqrt(2.0), pixelsPerMetre = 64.0 / filmWidth;
    const double hx = 0.08, hy = -0.05;
    const Scene scene = load(dir, sceneText(D, 6.0, emitterAt(hx, hy, D)));
    const Spot p = spotOf(scene, 64);
    // pbrt's film x is mirrored: the image of +x (right) lands right of centre.
    EXPECT_NEAR(p.x, 32.0 - m * hx * pixelsPerMetre, 0.5) << "m " << m;
    EXPECT_NEAR(p.y, 32.0 + m * hy * pixelsPerMetre, 0.5) << "image rows run down";
    EXPECT_LT(p.rms, 1.2) << "in focus";
    // At a quarter of the distance, through the whole stop (10 mm radius): the
    // paraxial image lies 4.2 mm behind the film, a blur disk of radius
    // 10 · 4.2 / 54.6 mm = 3.5 pixels (RMS 2.5).
    const Scene nearer = load(dir, sceneText(D, 20.0, emitterAt(hx / 4.0, hy / 4.0, D / 4.0)));
    const Spot blurred = spotOf(nearer, 64);
    EXPECT_GT(blurred.rms, 1.8) << "out of focus";
    EXPECT_LT(blurred.rms, 3.2);
}

// Focus at infinity (a focus distance of 1e20, where pbrt's formula cancels
// to nothing): the film at the back focal distance, where parallel rays meet
// (the system matrix's A = 0 for an object at infinity); a stop exactly as
// wide as the file's is not clamped; a pupil the first search misses (a
// front aperture of 0.08 mm) is found by the second.
TEST(CameraRealistic, FocusAtInfinityTheWholeStopAndATinyPupil) {
    test::TempDir dir("kdar-realistic-inf");
    const Scene inf = load(dir, sceneText(1e20, 6.0, "LightSource \"point\"\n"));
    ASSERT_TRUE(inf.camera.realistic);
    double lo = 0.02, hi = 0.2;  // A(s) of the matrix from the front vertex to the film
    auto a = [](double s) { return mul(travel(kGap + s), mul(surface(-kR, kN, 1.0), mul(travel(kT), surface(kR, 1.0, kN)))).a; };
    for (int i = 0; i < 200; ++i) ((a(lo) < 0.0) == (a(0.5 * (lo + hi)) < 0.0) ? lo : hi) = 0.5 * (lo + hi);
    EXPECT_NEAR(inf.camera.lensElements.back().y, 0.5 * (lo + hi), 2e-6) << "the back focal distance";
    EXPECT_TRUE(inf.approximations.empty()) << inf.approximations.front();
    const Scene whole = load(dir, sceneText(2.0, 20.0, "LightSource \"point\"\n"));
    EXPECT_TRUE(whole.approximations.empty()) << "20 mm is the stop's own diameter: " << whole.approximations.front();
    std::ofstream(dir.file("lens.dat")) << "50 5 1.5 0.08\n-50 0 1 20\n";
    const Scene tiny = parseSceneString(sceneText(2.0, 1.0, "LightSource \"point\"\n"), dir.file("s.pbrt"));
    ASSERT_EQ(tiny.camera.exitPupilBounds.size(), 64u);
    EXPECT_LT(tiny.camera.exitPupilBounds[0].x, tiny.camera.exitPupilBounds[0].z) << "the centre's pupil is found";
}

std::string loadError(const test::TempDir& dir, const std::string& text, const char* lens = kLensFile) {
    std::ofstream(dir.file("lens.dat")) << lens;
    try {
        parseSceneString(text, dir.file("s.pbrt"));
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(CameraRealistic, BadLensesAndParametersAreErrorsAtTheParameter) {
    test::TempDir dir("kdar-realistic-errors");
    auto expectIn = [](const std::string& msg, std::vector<std::string> parts) {
        for (const std::string& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << part << " not in: " << msg;
    };
    const std::string film = "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n";
    expectIn(loadError(dir, "Camera \"realistic\"\n" + film), {"s.pbrt:1:1", "needs a \"string lensfile\""});
    expectIn(loadError(dir, "Camera \"realistic\" \"string lensfile\" \"lens.dat\"\n" + film, "50 5 1.5 30\n-50 5 1\n"),
             {"s.pbrt:1:20", "7 numbers", "4 per interface"});
    expectIn(loadError(dir, "Camera \"realistic\" \"string lensfile\" \"lens.dat\"\n" + film, "0 40 0 20\n"),
             {"no refracting interface"});
    expectIn(loadError(dir, "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" 0.05\n" + film),
             {"focusdistance 0.05 is too short"});
    expectIn(loadError(dir, "Camera \"realistic\" \"string lensfile\" \"none.dat\"\n" + film), {"none.dat"});
    expectIn(loadError(dir, "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"string aperture\" \"star\"\n" + film),
             {"unsupported parameter \"aperture\"", "circular aperture stop"});
    expectIn(loadError(dir, "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float lensradius\" 0.1\n" + film),
             {"unknown parameter", "lensradius"});
    // A stop wider than the lens allows is clamped, as pbrt-v4 warns.
    std::ofstream(dir.file("lens.dat")) << kLensFile;
    const Scene wide = parseSceneString(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float aperturediameter\" 25\n" + film +
            "LightSource \"point\"\n",
        dir.file("s.pbrt"));
    ASSERT_FALSE(wide.approximations.empty());
    EXPECT_NE(wide.approximations[0].find("aperturediameter 25 mm is greater than the stop's largest, 20 mm"),
              std::string::npos)
        << wide.approximations[0];
}

}  // namespace
}  // namespace kdar
