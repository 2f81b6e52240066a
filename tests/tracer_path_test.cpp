// tracer_path_test.cpp — path tracing (Integrator "path", shaders/tracer/shading.h)
// against closed forms: inside an emitting, diffusely reflecting sphere every
// path vertex sees the same radiance, so a pixel with paths of at most N
// vertices is Le·(1 + ρ + … + ρ^N) (maxdepth N), Le/(1 − ρ) without a limit
// (Russian roulette must stay unbiased); a furnace of coated and conductor
// lobes keeps energy below the incoming; both tracers give the same samples.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "green_mean.h"
#include "kdar/sampler.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

// A camera at the centre of a two-sided emitting sphere of reflectance rho.
std::string enclosure(const std::string& integrator, float rho, const std::string& material = "") {
    const std::string mat = material.empty()
                                ? "Material \"diffuse\" \"rgb reflectance\" [" + std::to_string(rho) + " " +
                                      std::to_string(rho) + " " + std::to_string(rho) + "]\n"
                                : material + "\n";
    return "LookAt 0 0 0  0 0 1  0 1 0\n"
           "Camera \"perspective\" \"float fov\" 60\n"
           "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16 \"string filename\" \"x.exr\"\n" +
           integrator +
           "\nWorldBegin\n"
           "AttributeBegin\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"bool twosided\" true\n" +
           mat + "Shape \"sphere\" \"float radius\" 10\nAttributeEnd\n";
}

using test::Mean;

Mean render(const std::string& text, int spp, TracerKind tracer = TracerKind::Embree, uint32_t seed = 1) {
    return test::greenMean(text, "enclosure.pbrt", spp, tracer, seed);
}

double geometric(double rho, int terms) {
    double s = 0.0, t = 1.0;
    for (int i = 0; i < terms; ++i, t *= rho) s += t;
    return s;
}

}  // namespace

TEST(TracerPath, EnclosureGivesTheGeometricSeriesOfItsDepth) {
    const double rho = 0.5;
    for (int depth : {0, 1, 2, 5}) {
        const Mean m = render(enclosure("Integrator \"path\" \"integer maxdepth\" " + std::to_string(depth), float(rho)),
                              16);
        const double truth = geometric(rho, depth + 1);
        EXPECT_LT(std::abs(m.value - truth), 5.0 * m.standardError + 1e-4 * truth)
            << "maxdepth " << depth << ": " << m.value << " ± " << m.standardError << ", truth " << truth;
    }
}

// Russian roulette ends most paths after a few bounces; unbiased, the mean is
// Le / (1 − ρ).
TEST(TracerPath, RussianRouletteKeepsTheInfiniteSeriesUnbiased) {
    for (double rho : {0.5, 0.8}) {
        const Mean m = render(enclosure("Integrator \"path\" \"integer maxdepth\" 100", float(rho)), 32);
        const double truth = 1.0 / (1.0 - rho) - std::pow(rho, 101) / (1.0 - rho);
        EXPECT_LT(std::abs(m.value - truth), 5.0 * m.standardError)
            << "rho " << rho << ": " << m.value << " ± " << m.standardError << ", truth " << truth;
        EXPECT_GT(m.standardError, 0.0) << "roulette adds variance: a zero error means no path was cut";
    }
}

// Without an Integrator, and with pbrt-v3's "directlighting": one vertex, the
// render of before path tracing existed (Le·(1 + ρ)).
TEST(TracerPath, DirectLightingIsOneVertex) {
    for (const std::string& integrator : {std::string(), std::string("Integrator \"directlighting\"")}) {
        const Mean m = render(enclosure(integrator, 0.5f), 16);
        EXPECT_LT(std::abs(m.value - 1.5), 5.0 * m.standardError + 1e-4) << integrator << ": " << m.value;
    }
    const Scene plain = parseSceneString(enclosure("", 0.5f), "a.pbrt");
    EXPECT_EQ(plain.maxDepth, 1);
    EXPECT_EQ(parseSceneString(enclosure("Integrator \"path\"", 0.5f), "a.pbrt").maxDepth, 5) << "pbrt's default";
}

// MIS: below a one-sided quad light, a diffuse floor's second vertex can only
// be on the light (which sees nothing to light) or nowhere, so with maxdepth 2
// the light sample and the BSDF bounce, each weighted by the power heuristic,
// must add up to the direct lighting of maxdepth 1: the weights sum to one.
TEST(TracerPath, LightSampleAndBounceWeightsAddUpToTheDirectLight) {
    auto scene = [](int depth) {
        return "LookAt 0 3 0  0 0 0  0 0 1\n"
               "Camera \"perspective\" \"float fov\" 50\n"
               "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16 \"string filename\" \"x.exr\"\n"
               "Integrator \"path\" \"integer maxdepth\" " + std::to_string(depth) + "\n"
               "WorldBegin\n"
               "Material \"diffuse\" \"rgb reflectance\" [0.6 0.6 0.6]\n"
               "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] \"integer indices\" [0 2 1 0 3 2]\n"
               "AttributeBegin\n"
               "AreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
               "Shape \"trianglemesh\" \"point3 P\" [-0.5 1 -0.5  0.5 1 -0.5  0.5 1 0.5  -0.5 1 0.5] "
               "\"integer indices\" [0 1 2 0 2 3]\n"
               "AttributeEnd\n";
    };
    const Mean direct = render(scene(1), 64), mis = render(scene(2), 64);
    EXPECT_GT(direct.value, 0.01) << "the floor is lit";
    EXPECT_LT(std::abs(mis.value - direct.value), 5.0 * std::hypot(mis.standardError, direct.standardError))
        << "maxdepth 2 " << mis.value << " ± " << mis.standardError << ", direct " << direct.value << " ± "
        << direct.standardError;
}

// A white furnace for the glossy lobes: inside an enclosure of radiance 1 a
// surface reflects at most what it receives, and the MIS-weighted strategies
// (light sample and BSDF bounce) add up to the same value as the bounce alone
// would; for a lossless Lambert (ρ = 1) the series does not converge, so the
// lobes are checked at their single-scattering albedo ≤ 1: the mean stays
// within (1, 1 + depth] and above the pure emitter.
TEST(TracerPath, GlossyLobesConserveEnergyInAFurnace) {
    for (const std::string& mat :
         {std::string("Material \"conductor\" \"rgb reflectance\" [0.9 0.9 0.9] \"float roughness\" 0.3"),
          std::string("Material \"coateddiffuse\" \"rgb reflectance\" [0.5 0.5 0.5] \"float roughness\" 0.2")}) {
        const int depth = 4;
        const Mean m = render(enclosure("Integrator \"path\" \"integer maxdepth\" " + std::to_string(depth), 0.0f, mat), 32);
        EXPECT_GT(m.value, 1.0) << mat;
        EXPECT_LT(m.value, 1.0 + depth + 5.0 * m.standardError) << mat;
        EXPECT_TRUE(std::isfinite(m.value)) << mat;
    }
}

// The shared BVH tracer and Embree see the same paths: the same image mean
// within their (independent-looking) noise, every sample finite.
TEST(TracerPath, SharedAndEmbreeTracersAgree) {
    const std::string text = enclosure("Integrator \"path\" \"integer maxdepth\" 5", 0.7f);
    const Mean a = render(text, 16, TracerKind::Shared), b = render(text, 16, TracerKind::Embree);
    EXPECT_LT(std::abs(a.value - b.value), 5.0 * std::hypot(a.standardError, b.standardError) + 1e-3 * a.value)
        << a.value << " vs " << b.value;
}

TEST(TracerPath, IntegratorsAreRecordedWhereKdarApproximatesThem) {
    auto approximations = [](const std::string& integrator) {
        return parseSceneString(enclosure(integrator, 0.5f), "a.pbrt").approximations;
    };
    EXPECT_TRUE(approximations("Integrator \"path\" \"integer maxdepth\" 7").empty());
    const auto vol = approximations("Integrator \"volpath\"");
    ASSERT_EQ(vol.size(), 1u);
    EXPECT_NE(vol[0].find("no participating media"), std::string::npos) << vol[0];
    const auto bdpt = approximations("Integrator \"bdpt\"");
    ASSERT_EQ(bdpt.size(), 1u);
    EXPECT_NE(bdpt[0].find("path tracing"), std::string::npos) << bdpt[0];
    const auto deep = approximations("Integrator \"path\" \"integer maxdepth\" 1000");
    ASSERT_EQ(deep.size(), 1u);
    EXPECT_NE(deep[0].find("clamped to 100"), std::string::npos) << deep[0];
    EXPECT_EQ(parseSceneString(enclosure("Integrator \"path\" \"integer maxdepth\" 1000", 0.5f), "a.pbrt").maxDepth, 100);
    EXPECT_THROW(parseSceneString(enclosure("Integrator \"path\" \"integer maxdepth\" -1", 0.5f), "a.pbrt"), std::exception);
}

}  // namespace kdar
