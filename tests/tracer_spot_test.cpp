// tracer_spot_test.cpp — pbrt-v4's spotlight (LightSource "spot") and the
// "power" of point-like lights, against closed forms (label cpu).
//
// A diffuse plane y = 0 seen from straight above, lit by a spotlight at height
// h aimed straight down: a plane point at offset (px, pz) from the axis gets
// E = I · s(cos θ) · cos θ / d², d² = h² + px² + pz², cos θ = h / d, and
// reflects R/π · E. s is pbrt-v4's smoothstep between cos(coneangle) and
// cos(coneangle − conedeltaangle): 1 inside the inner cone, 0 outside the
// outer. The camera looks down the same axis, so the plane point of image
// point (x, y) is at (±H·t·(2x − 1), ±H·t·(2y − 1)), t = tan(fov/2), on a
// square film: each offset enters squared, so the signs do not matter.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "kdar/render_space.h"
#include "scene/pbrt_parser.h"
#include "scene_errors.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEye = 4.0;                   // camera height H
constexpr double kTanHalfFov = 0.57735026919;  // tan(30°): fov 60

std::string sceneText(const std::string& lights) {
    return "LookAt 0 4 0  0 0 0  0 0 1\n"
           "Camera \"perspective\" \"float fov\" 60\n"
           "Film \"rgb\" \"integer xresolution\" 32 \"integer yresolution\" 32\n"
           "WorldBegin\n" +
           lights +
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-50 0 -50  50 0 -50  50 0 50  -50 0 50] "
           "\"integer indices\" [0 2 1 0 3 2]\n";
}

double smoothstep(double x, double a, double b) {
    if (a == b) return x < a ? 0.0 : 1.0;
    const double t = std::min(std::max((x - a) / (b - a), 0.0), 1.0);
    return t * t * (3.0 - 2.0 * t);
}

struct Probe {
    float x, y;  // image point
    double px() const { return kEye * kTanHalfFov * (2.0 * x - 1.0); }
    double pz() const { return kEye * kTanHalfFov * (2.0 * y - 1.0); }
};

float render(const Scene& scene, TracerKind tracer, Probe p) {
    auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), tracer, 32, 32);
    std::vector<float> pt(std::size_t(f->space().D()), 0.5f);
    pt[0] = p.x;
    pt[1] = p.y;
    SampleValue v;
    f->evaluate(pt.data(), 1, &v);
    return v.rgb[0];
}

// The pixel value of a spot at height h aimed down, intensity I, whose cone is
// measured in a space where world x is multiplied by sx (a Scale sx 1 1 before
// the light: A⁻¹ v = (vx / sx, vy, vz)).
double expectedSpot(Probe p, double h, double I, double cone, double delta, double sx = 1.0) {
    const double d2 = h * h + p.px() * p.px() + p.pz() * p.pz();
    const double cosSurface = h / std::sqrt(d2);
    const double lx = p.px() / sx, l2 = h * h + lx * lx + p.pz() * p.pz();
    const double cosLight = h / std::sqrt(l2);
    const double falloff = smoothstep(cosLight, std::cos(cone * kPi / 180.0), std::cos((cone - delta) * kPi / 180.0));
    return 0.5 / kPi * I * falloff * cosSurface / d2;
}

// Within float rounding of the camera ray and of cos θ: relative to the value,
// and to the peak (at the falloff's edges the value is a small difference);
// far outside the cone the value is exactly 0.
void expectPixel(float got, double want, double peak, Probe p, double cosLight, double cosEnd) {
    if (cosLight < cosEnd - 1e-3) EXPECT_EQ(got, 0.0f) << p.x << " " << p.y;
    else EXPECT_NEAR(got, want, 2e-4 * want + 1e-5 * peak) << p.x << " " << p.y;
}

double cosLightOf(Probe p, double h, double sx) {
    const double lx = p.px() / sx;
    return h / std::sqrt(h * h + lx * lx + p.pz() * p.pz());
}

const std::vector<Probe>& probes() {
    static const std::vector<Probe> p = [] {
        std::vector<Probe> out;
        for (float x : {0.5f, 0.55f, 0.6f, 0.64f, 0.68f, 0.72f, 0.8f, 0.95f})
            for (float y : {0.5f, 0.58f, 0.3f}) out.push_back({x, y});
        return out;
    }();
    return p;
}

TEST(TracerSpot, IrradianceFollowsPbrtsSmoothstepCone) {
    // Height 2, cone 30°, falloff from 20°: the probes cover the inner cone,
    // the falloff band and the dark outside (x ≥ 0.72: θ > 30°).
    const Scene scene = parseSceneString(sceneText("LightSource \"spot\" \"point3 from\" [0 2 0] \"point3 to\" "
                                                   "[0 0 0] \"float coneangle\" 30 \"float conedeltaangle\" 10 "
                                                   "\"rgb I\" [8 8 8]\n"),
                                         "spot.pbrt");
    ASSERT_EQ(scene.lights.size(), 1u);
    ASSERT_EQ(scene.lights[0].kind, LightKind::Spot);
    int inner = 0, band = 0, dark = 0;
    for (const Probe& p : probes()) {
        const double want = expectedSpot(p, 2.0, 8.0, 30.0, 10.0);
        for (TracerKind tracer : {TracerKind::Shared, TracerKind::Embree})
            expectPixel(render(scene, tracer, p), want, 0.5 / kPi * 8.0 / 4.0, p, cosLightOf(p, 2.0, 1.0),
                        std::cos(30.0 * kPi / 180.0));
        const double cosT = cosLightOf(p, 2.0, 1.0);
        inner += cosT >= std::cos(20.0 * kPi / 180.0);
        band += cosT < std::cos(20.0 * kPi / 180.0) && cosT > std::cos(30.0 * kPi / 180.0);
        dark += want == 0.0;
    }
    EXPECT_GE(inner, 3);
    EXPECT_GE(band, 4);
    EXPECT_GE(dark, 6);
}

TEST(TracerSpot, ANarrowSpotWithTheDefaultDeltaFadesFromTheirDifference) {
    // coneangle 3 and the default conedeltaangle 5: pbrt-v4's cos(3 − 5) = cos 2,
    // so full intensity to 2°, the smoothstep to 3°, dark beyond (at height 2:
    // radii 0.070 and 0.105, image offsets 0.015 and 0.023).
    const Scene scene = parseSceneString(sceneText("LightSource \"spot\" \"point3 from\" [0 2 0] \"point3 to\" "
                                                   "[0 0 0] \"float coneangle\" 3 \"rgb I\" [8 8 8]\n"),
                                         "spot.pbrt");
    int band = 0;
    for (float x : {0.5f, 0.505f, 0.512f, 0.5165f, 0.5195f, 0.522f, 0.53f}) {
        const Probe p{x, 0.5f};
        const double want = expectedSpot(p, 2.0, 8.0, 3.0, 5.0);
        expectPixel(render(scene, TracerKind::Shared, p), want, 0.5 / kPi * 8.0 / 4.0, p, cosLightOf(p, 2.0, 1.0),
                    std::cos(3.0 * kPi / 180.0));
        const double c = cosLightOf(p, 2.0, 1.0);
        band += c < std::cos(2.0 * kPi / 180.0) && c > std::cos(3.0 * kPi / 180.0);
    }
    EXPECT_GE(band, 2);
}

TEST(TracerSpot, TheConeIsMeasuredInTheLightsOwnSpace) {
    // Scale 2 1 1 before the light: pbrt-v4 takes θ of A⁻¹v, so the cone is
    // twice as wide along world x as along z (and the position is scaled).
    const Scene scene = parseSceneString(sceneText("AttributeBegin\nScale 2 1 1\nLightSource \"spot\" \"point3 "
                                                   "from\" [0 2 0] \"point3 to\" [0 0 0] \"float coneangle\" 30 "
                                                   "\"float conedeltaangle\" 10 \"rgb I\" [8 8 8]\nAttributeEnd\n"),
                                         "spot.pbrt");
    int differ = 0;
    for (const Probe& p : probes()) {
        const double want = expectedSpot(p, 2.0, 8.0, 30.0, 10.0, 2.0);
        expectPixel(render(scene, TracerKind::Shared, p), want, 0.5 / kPi * 8.0 / 4.0, p, cosLightOf(p, 2.0, 2.0),
                    std::cos(30.0 * kPi / 180.0));
        differ += std::fabs(want - expectedSpot(p, 2.0, 8.0, 30.0, 10.0)) > 1e-3 * want;
    }
    EXPECT_GE(differ, 6);  // the scaled cone is not the unscaled one at these probes
}

TEST(TracerSpot, PowerSetsTheLuminousPowerOfPointAndSpotLights) {
    // pbrt-v4: I · scale · power / k_e with k_e = 4π (point) or
    // 2π((1 − cos start) + (cos start − cos end) / 2) (spot); "rgb I" is kept as written.
    const double cosEnd = std::cos(40.0 * kPi / 180.0), cosStart = std::cos(25.0 * kPi / 180.0);
    const double keSpot = 2.0 * kPi * ((1.0 - cosStart) + (cosStart - cosEnd) / 2.0);
    const Scene spot = parseSceneString(sceneText("LightSource \"spot\" \"point3 from\" [0 2 0] \"point3 to\" [0 0 0] "
                                                  "\"float coneangle\" 40 \"float conedeltaangle\" 15 \"rgb I\" "
                                                  "[2 2 2] \"float scale\" 3 \"float power\" 100\n"),
                                        "spot.pbrt");
    EXPECT_NEAR(spot.lights[0].radiance.x, 2.0 * 3.0 * 100.0 / keSpot, 1e-4 * 600.0 / keSpot);
    const Probe centre{0.5f, 0.5f};
    EXPECT_NEAR(render(spot, TracerKind::Shared, centre), expectedSpot(centre, 2.0, 600.0 / keSpot, 40.0, 15.0),
                2e-4 * expectedSpot(centre, 2.0, 600.0 / keSpot, 40.0, 15.0));
    const Scene point = parseSceneString(
        sceneText("LightSource \"point\" \"point3 from\" [0 2 0] \"rgb I\" [2 2 2] \"float power\" 100\n"), "p.pbrt");
    EXPECT_NEAR(point.lights[0].radiance.x, 200.0 / (4.0 * kPi), 1e-4 * 200.0 / (4.0 * kPi));
    // No power (or pbrt's "absent" -1): the intensity as written.
    const Scene plain = parseSceneString(
        sceneText("LightSource \"point\" \"point3 from\" [0 2 0] \"rgb I\" [2 2 2] \"float power\" -1\n"), "p.pbrt");
    EXPECT_EQ(plain.lights[0].radiance.x, 2.0f);
}

TEST(TracerSpot, ImpossibleConesAreRefusedAtTheParameter) {
    struct Case {
        std::string params, column, words;
    };
    const std::vector<Case> cases = {
        {"\"float coneangle\" 0", "20", "coneangle must be in (0, 180]"},
        {"\"float coneangle\" 200", "20", "coneangle must be in (0, 180]"},
        {"\"float conedeltaangle\" -1", "20", "conedeltaangle (-1) must be in [0, 2 × coneangle] = [0, 60]"},
        {"\"float coneangle\" 10 \"float conedeltaangle\" 21", "41", "conedeltaangle (21) must be in [0, 2 × coneangle]"},
        {"\"float coneangle\" 2", "20", "conedeltaangle (5, the default) must be in [0, 2 × coneangle] = [0, 4]"},
        {"\"point3 from\" [1 1 1] \"point3 to\" [1 1 1]", "1", "'from' and 'to' must differ"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.params);
        test::expectMentions(test::parseError("WorldBegin\nLightSource \"spot\" " + c.params + "\n", "bad.pbrt"),
                             {"bad.pbrt:2:" + c.column + ":", c.words});
    }
}

}  // namespace
}  // namespace kdar
