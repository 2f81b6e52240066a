// tracer_anisotropic_test.cpp — the anisotropic GGX lobe of shaders/tracer/bsdf.h
// (pbrt's uroughness ≠ vroughness on a conductor or a dielectric) and its
// orientation by the hit's dpdu (shading.h, hit_material.h trShadingTangent).
// The value against pbrt-v4's TrowbridgeReitzDistribution written in its own
// angular form, in double; the density against the sampler and the albedo two
// ways; equal alphas through the anisotropic formulas give the isotropic lobe;
// the lobe is wide along the tangent by uroughness; and in a render, swapping
// the alphas and turning the uv by 90° gives the same image, with both tracers.
#include "tracer/shader_kernels.h"

#include <gtest/gtest.h>

#include <cstring>

#include <cmath>
#include <complex>
#include <random>
#include <string>

#include "bsdf_probe.h"
#include "render_scene_text.h"

namespace kdar {
namespace {

using shader::GpuMaterial;
using test::Bsdf;
using test::uniformSphere;

const glm::vec3 kNormal(0.0f, 0.0f, 1.0f);

// A tangent of the plane z = 0 at angle phi from x: the frame (t, n × t, n) is
// turned, so nothing below can pass by treating x as the tangent.
glm::vec3 tangentAt(float phi) { return glm::vec3(std::cos(phi), std::sin(phi), 0.0f); }

GpuMaterial anisoConductor(float ax, float ay, glm::vec3 t) {
    GpuMaterial m{};
    m.kind = glm::uvec4(TR_MAT_CONDUCTOR, 0u, 0u, 0u);
    m.eta = glm::vec4(0.2f, 0.9f, 1.1f, 0.0f);
    m.k = glm::vec4(3.9f, 2.4f, 2.1f, 0.0f);
    m.specular = glm::vec4(0.0f, 0.0f, 0.0f, ax);
    m.aniso = glm::vec4(t, ay);
    return m;
}

GpuMaterial anisoGlass(float ior, float ax, float ay, glm::vec3 t) {
    GpuMaterial m{};
    m.kind = glm::uvec4(TR_MAT_DIELECTRIC, 0u, 0u, 0u);
    m.eta = glm::vec4(ior, 0.0f, 0.0f, 0.0f);
    m.specular = glm::vec4(0.04f, 0.04f, 0.04f, ax);
    m.aniso = glm::vec4(t, ay);
    return m;
}

glm::vec3 upper(std::mt19937& rng) {
    glm::vec3 w = uniformSphere(rng);
    w.z = std::fabs(w.z) + 0.02f;
    return glm::normalize(w);
}

// pbrt-v4's TrowbridgeReitzDistribution in its angular form, in the frame of
// tangent t about +z: D(wm) = 1/(π αx αy cos⁴θ (1 + tan²θ (cos²φ/αx² + sin²φ/αy²))²),
// Λ(w) = (√(1 + α(φ)² tan²θ) − 1)/2 with α(φ)² = cos²φ αx² + sin²φ αy².
struct PbrtTrowbridgeReitz {
    double ax, ay;
    glm::dvec3 t, b;
    void local(glm::dvec3 w, double& cos2Phi, double& sin2Phi, double& tan2Theta) const {
        const double x = glm::dot(w, t), y = glm::dot(w, b), z = w.z;
        const double s2 = x * x + y * y;
        cos2Phi = s2 > 0.0 ? x * x / s2 : 1.0;
        sin2Phi = s2 > 0.0 ? y * y / s2 : 0.0;
        tan2Theta = s2 / (z * z);
    }
    double D(glm::dvec3 wm) const {
        double c2, s2, tan2;
        local(wm, c2, s2, tan2);
        const double cos4 = wm.z * wm.z * wm.z * wm.z;
        const double e = tan2 * (c2 / (ax * ax) + s2 / (ay * ay));
        return 1.0 / (M_PI * ax * ay * cos4 * (1.0 + e) * (1.0 + e));
    }
    double lambda(glm::dvec3 w) const {
        double c2, s2, tan2;
        local(w, c2, s2, tan2);
        const double alpha2 = c2 * ax * ax + s2 * ay * ay;
        return 0.5 * (std::sqrt(1.0 + alpha2 * tan2) - 1.0);
    }
};

TEST(TracerAnisotropic, AnAnisotropicConductorIsPbrtsTrowbridgeReitz) {
    std::mt19937 rng(5);
    for (float phi : {0.0f, 0.7f, 2.4f})
        for (glm::vec2 alphas : {glm::vec2(0.1f, 0.4f), glm::vec2(0.5f, 0.05f), glm::vec2(1.0f, 0.3f)}) {
            const glm::vec3 t = tangentAt(phi);
            const GpuMaterial m = anisoConductor(alphas.x, alphas.y, t);
            const Bsdf bsdf(m);
            const PbrtTrowbridgeReitz tr{alphas.x, alphas.y, glm::dvec3(t), glm::dvec3(glm::cross(kNormal, t))};
            for (int i = 0; i < 200; ++i) {
                const glm::vec3 wo = upper(rng), wi = upper(rng);
                const glm::dvec3 h = glm::normalize(glm::dvec3(wo) + glm::dvec3(wi));
                const double co = wo.z, ci = wi.z, oh = glm::dot(glm::dvec3(wo), h);
                const double G = 1.0 / (1.0 + tr.lambda(glm::dvec3(wo)) + tr.lambda(glm::dvec3(wi)));
                const glm::vec3 f = bsdf.f(kNormal, wo, wi, true);
                for (int c = 0; c < 3; ++c) {
                    const std::complex<double> n(m.eta[c], m.k[c]);
                    const std::complex<double> cosT = std::sqrt(1.0 - (1.0 - oh * oh) / (n * n));
                    const double F = 0.5 * (std::norm((n * oh - cosT) / (n * oh + cosT)) +
                                            std::norm((oh - n * cosT) / (oh + n * cosT)));
                    const double expected = tr.D(h) * G * F / (4.0 * co * ci);
                    EXPECT_NEAR(f[c], expected, 5e-4 * expected + 1e-6)
                        << "alphas " << alphas.x << " " << alphas.y << " phi " << phi << " co " << co << " ci " << ci;
                }
            }
        }
}

// The sampler draws what the density says (its integral over the sphere is the
// share of draws it keeps) and the albedo by BSDF sampling is the albedo by
// uniform directions, for wo at several azimuths about the tangent.
TEST(TracerAnisotropic, TheDensityIsTheSamplersAndBothAlbedosAgree) {
    const int n = 150000;
    const glm::vec3 t = tangentAt(0.7f);
    struct Case {
        const char* what;
        GpuMaterial m;
    };
    for (const Case& c : {Case{"conductor 0.6 x 0.2", anisoConductor(0.6f, 0.2f, t)},
                          Case{"glass 0.25 x 0.6", anisoGlass(1.5f, 0.25f, 0.6f, t)}}) {
        const Bsdf b(c.m);
        for (bool front : {true, false})
            for (float phi : {0.0f, 1.0f, 2.2f})
                for (float cosO : {0.9f, 0.4f}) {
                    if ((phi == 1.0f) != (cosO == 0.4f)) continue;  // 3 of the 6: each azimuth, both cosines
                    const float sinO = std::sqrt(1.0f - cosO * cosO);
                    const glm::vec3 wo(sinO * std::cos(phi), sinO * std::sin(phi), cosO);
                    const test::Albedos a = test::albedos(b, wo, front, n);
                    const std::string at = std::string(c.what) + (front ? " outside" : " inside") + " phi " +
                                           std::to_string(phi) + " cos " + std::to_string(cosO);
                    EXPECT_NEAR(a.pdfIntegral, a.sampledFraction, 0.05 * a.sampledFraction) << at;
                    EXPECT_NEAR(a.uniform, a.sampled, 0.05 * a.sampled + 1e-3) << at;
                    EXPECT_GT(a.sampledFraction, 0.5) << at;
                }
    }
}

// The anisotropic formulas (components in the tangent frame) with αx = αy are
// the isotropic lobe's (cosines only), for reflection and transmission.
TEST(TracerAnisotropic, EqualAlphasThroughTheAnisotropicFormulasAreTheIsotropicLobe) {
    std::mt19937 rng(9);
    const glm::vec3 t = tangentAt(1.3f);
    for (float alpha : {0.02f, 0.3f, 0.9f})
        for (bool glass : {false, true}) {
            GpuMaterial aniso = glass ? anisoGlass(1.7f, alpha, alpha, t) : anisoConductor(alpha, alpha, t);
            GpuMaterial iso = aniso;
            iso.aniso = glm::vec4(0.0f);
            const Bsdf a(aniso), i(iso);
            for (int k = 0; k < 300; ++k) {
                const glm::vec3 wo = upper(rng);
                glm::vec3 wi = uniformSphere(rng);
                if (!glass) wi = upper(rng);
                for (bool front : {true, false}) {
                    const float fi = i.f(kNormal, wo, wi, front).x, pi = i.pdf(kNormal, wo, wi, front);
                    EXPECT_NEAR(a.f(kNormal, wo, wi, front).x, fi, 2e-4f * fi + 1e-7f) << alpha << " " << glass;
                    EXPECT_NEAR(a.pdf(kNormal, wo, wi, front), pi, 2e-4f * pi + 1e-7f) << alpha << " " << glass;
                }
            }
        }
}

// uroughness (αx) spreads the lobe along the tangent, vroughness across it.
TEST(TracerAnisotropic, TheLobeIsWideAlongTheTangentByItsFirstAlpha) {
    const glm::vec3 t = tangentAt(0.7f), b = glm::cross(kNormal, t);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    for (bool swap : {false, true}) {
        const Bsdf bsdf(anisoConductor(swap ? 0.05f : 0.5f, swap ? 0.5f : 0.05f, t));
        double along = 0.0, across = 0.0;
        int kept = 0;
        for (int i = 0; i < 20000; ++i) {
            glm::vec3 wi;
            if (!bsdf.sample(kNormal, kNormal, true, U(rng), U(rng), U(rng), wi)) continue;
            along += std::fabs(glm::dot(wi, t));
            across += std::fabs(glm::dot(wi, b));
            ++kept;
        }
        ASSERT_GT(kept, 15000);
        // Reflected about h, wi's tangential components are twice h's: about 2α each.
        if (!swap) {
            EXPECT_GT(along, 5.0 * across);
        } else {
            EXPECT_GT(across, 5.0 * along);
        }
    }
}

// In a render the tangent is the hit's dpdu: a quad whose u runs along x with
// alphas (a, b) is the quad whose u runs along y with (b, a) (the same lobe at
// every point), and not the one with (b, a) along x.
TEST(TracerAnisotropic, TheLobeFollowsTheSurfacesDpdu) {
    auto scene = [](float u, float v, bool uAlongY) {
        return std::string(
                   "LookAt 0 0 3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
                   "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24 \"string filename\" \"a.exr\"\n"
                   "WorldBegin\nLightSource \"point\" \"point3 from\" [0.4 0.3 1.2] \"rgb I\" [3 3 3]\n"
                   "Material \"conductor\" \"rgb reflectance\" [0.9 0.8 0.7] \"bool remaproughness\" false "
                   "\"float uroughness\" ") +
               std::to_string(u) + " \"float vroughness\" " + std::to_string(v) +
               "\nShape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"integer indices\" [0 1 2 0 2 3] "
               "\"point2 uv\" " +
               (uAlongY ? "[0 0  0 1  1 1  1 0]" : "[0 0  1 0  1 1  0 1]") + "\n";
    };
    for (TracerKind tracer : {TracerKind::Embree, TracerKind::Shared}) {
        const auto render = [&](const std::string& text) {
            return test::renderSceneText(text, "aniso.pbrt", 24, 24, 8, tracer, 4).image.rgb;
        };
        const std::vector<float> wideX = render(scene(0.4f, 0.03f, false));
        const std::vector<float> turned = render(scene(0.03f, 0.4f, true));
        const std::vector<float> wideY = render(scene(0.03f, 0.4f, false));
        double sum = 0.0, turnedDiff = 0.0, swappedDiff = 0.0;
        for (size_t i = 0; i < wideX.size(); ++i) {
            sum += wideX[i];
            turnedDiff += std::fabs(double(turned[i]) - wideX[i]);
            swappedDiff += std::fabs(double(wideY[i]) - wideX[i]);
        }
        ASSERT_GT(sum, 0.0);
        EXPECT_LT(turnedDiff, 1e-4 * sum);   // rounding only: the same samples of the same lobe
        EXPECT_GT(swappedDiff, 0.2 * sum);  // the highlight stretched the other way
    }
}

// A textured pair is the same lobe per hit: constant textures of u and v
// render the bits of the given pair (both tracers), which is not the lobe of
// their average (what a textured pair was before: scene-format.md).
TEST(TracerAnisotropic, ATexturedPairIsTheGivenPairPerHit) {
    const std::string head =
        "LookAt 0 0 3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
        "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24 \"string filename\" \"a.exr\"\n"
        "WorldBegin\nLightSource \"point\" \"point3 from\" [0.4 0.3 1.2] \"rgb I\" [3 3 3]\n"
        "Texture \"u\" \"float\" \"constant\" \"float value\" 0.4\n"
        "Texture \"v\" \"float\" \"constant\" \"float value\" 0.03\n";
    const std::string quad =
        "\nShape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"integer indices\" [0 1 2 0 2 3] "
        "\"point2 uv\" [0 0  1 0  1 1  0 1]\n";
    const std::string material = "Material \"conductor\" \"rgb reflectance\" [0.9 0.8 0.7] \"bool remaproughness\" false ";
    for (TracerKind tracer : {TracerKind::Embree, TracerKind::Shared}) {
        const auto render = [&](const std::string& text) {
            return test::renderSceneText(text, "aniso.pbrt", 24, 24, 8, tracer, 4).image.rgb;
        };
        const std::vector<float> given = render(head + material + "\"float uroughness\" 0.4 \"float vroughness\" 0.03" + quad);
        const std::vector<float> textured = render(head + material + "\"texture uroughness\" \"u\" \"texture vroughness\" \"v\"" + quad);
        const std::vector<float> averaged = render(head + material + "\"float roughness\" 0.215" + quad);
        ASSERT_EQ(given.size(), textured.size());
        EXPECT_EQ(std::memcmp(given.data(), textured.data(), given.size() * sizeof(float)), 0)
            << "a constant textured pair is the given pair";
        double sum = 0.0, diff = 0.0;
        for (size_t i = 0; i < given.size(); ++i) sum += given[i], diff += std::fabs(double(averaged[i]) - given[i]);
        ASSERT_GT(sum, 0.0);
        EXPECT_GT(diff, 0.1 * sum) << "the pair is not its average";
    }
}

}  // namespace
}  // namespace kdar
