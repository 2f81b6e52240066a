// pbrt_materials_test.cpp — materials, named materials, spectra and emission
// spectra reduced to kdar's Scene, checked against hand-computed values (the
// lights: pbrt_lights_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>

#include "kdar/error.h"
#include "scene/cie.h"
#include "scene/pbrt_parser.h"
#include "scene/pbrt_spectra.h"
#include "tracer/shader_kernels.h"
#include "scene_checks.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::expectNear;
using kdar::test::hasApproximation;

namespace {

Scene parse(const std::string& text, const LoadOptions& o = {}) { return parseSceneString(text, "mat.pbrt", o); }

// The material of the only shape in "WorldBegin <material line> Shape sphere".
Material materialOf(const std::string& line, Scene* keep = nullptr) {
    // The light keeps the no-lights record out of the approximations checked here.
    Scene s = parse("WorldBegin\n" + line + "\nShape \"sphere\"\nLightSource \"point\"\n");
    EXPECT_EQ(s.shapes.size(), 1u);
    Material m = s.materials.at(s.shapes.at(0).material);
    if (keep) *keep = s;
    return m;
}



}  // namespace

TEST(PbrtMaterials, ShapesWithoutMaterialGetTheDefault) {
    Scene s = parse("WorldBegin\nShape \"sphere\"\n");
    EXPECT_EQ(s.shapes[0].material, 0);
}

TEST(PbrtMaterials, Diffuse) {
    Material m = materialOf("Material \"diffuse\" \"rgb reflectance\" [0.2 0.4 0.6]");
    EXPECT_EQ(m.kind, MaterialKind::Diffuse);
    expectNear(m.reflectance, {0.2f, 0.4f, 0.6f});
    Material g = materialOf("Material \"diffuse\"");
    expectNear(g.reflectance, {0.5f, 0.5f, 0.5f});
}

TEST(PbrtMaterials, ConductorWithReflectanceAndRemappedRoughness) {
    Scene s;
    Material m = materialOf("Material \"conductor\" \"rgb reflectance\" [0.9 0.8 0.7] \"float roughness\" 0.09", &s);
    EXPECT_EQ(m.kind, MaterialKind::Conductor);
    expectNear(m.specular, {0.9f, 0.8f, 0.7f});
    EXPECT_NEAR(m.roughness, 0.3f, 1e-6f);  // alpha = sqrt(roughness)
    EXPECT_TRUE(s.approximations.empty());
    Material raw = materialOf(
        "Material \"conductor\" \"rgb reflectance\" [1 1 1] \"float roughness\" 0.09 \"bool remaproughness\" false");
    EXPECT_NEAR(raw.roughness, 0.09f, 1e-6f);
}

// pbrt's uroughness and vroughness stay two alphas on a conductor and a
// dielectric (an anisotropic lobe, shaders/tracer/bsdf.h): u's along dpdu, each
// remapped; a coat's (a layer's frame has no tangent) are still averaged, and
// recorded. Smooth is pbrt's EffectivelySmooth: both alphas below 1e-3.
TEST(PbrtMaterials, UAndVRoughnessesStayTwoAlphas) {
    Scene s;
    Material c = materialOf("Material \"conductor\" \"float uroughness\" 0.01 \"float vroughness\" 0.09", &s);
    EXPECT_NEAR(c.roughness, 0.1f, 1e-6f);
    EXPECT_NEAR(c.vRoughness, 0.3f, 1e-6f);
    EXPECT_FALSE(c.smooth);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
    Material g = materialOf("Material \"dielectric\" \"float uroughness\" 0.3 \"float vroughness\" 0.05 "
                            "\"bool remaproughness\" false",
                            &s);
    EXPECT_NEAR(g.roughness, 0.3f, 1e-6f);
    EXPECT_NEAR(g.vRoughness, 0.05f, 1e-6f);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
    // The same roughness both ways is isotropic; one rough axis is not smooth.
    EXPECT_LT(materialOf("Material \"conductor\" \"float uroughness\" 0.04 \"float vroughness\" 0.04").vRoughness, 0.0f);
    Material half = materialOf("Material \"conductor\" \"float uroughness\" 0 \"float vroughness\" 0.04", &s);
    EXPECT_FALSE(half.smooth);
    EXPECT_TRUE(hasApproximation(s, "roughness alpha 0 raised to 0.001"));
    EXPECT_TRUE(materialOf("Material \"conductor\" \"float uroughness\" 0 \"float vroughness\" 1e-7").smooth);
    // Layers: averaged, recorded.
    Material coat = materialOf("Material \"coateddiffuse\" \"float uroughness\" 0.01 \"float vroughness\" 0.09", &s);
    EXPECT_NEAR(coat.roughness, std::sqrt(0.05f), 1e-6f);
    EXPECT_TRUE(hasApproximation(s, "anisotropic roughness averaged"));
    // A negative roughness is an error naming the parameter, whatever the other one.
    try {
        parse("WorldBegin\nMaterial \"conductor\" \"float uroughness\" 0.5 \"float vroughness\" -0.1\n");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("vroughness must be >= 0"), std::string::npos) << e.what();
    }
}

TEST(PbrtMaterials, ConductorEtaKAreKeptWithTheirNormalIncidenceColour) {
    // F0 = ((n-1)^2 + k^2) / ((n+1)^2 + k^2): n=2,k=0 → 1/9; n=2,k=1 → 2/10; n=1,k=0 → 0.
    Scene s;
    Material m = materialOf("Material \"conductor\" \"rgb eta\" [2 2 1] \"rgb k\" [0 1 0]", &s);
    expectNear(m.specular, {1.0f / 9.0f, 0.2f, 0.0f});
    expectNear(m.eta, {2.0f, 2.0f, 1.0f});
    expectNear(m.k, {0.0f, 1.0f, 0.0f});
    // The tracer evaluates the full Fresnel term of (eta, k): no approximation,
    // so a strict load accepts it.
    EXPECT_FALSE(hasApproximation(s, "mat.pbrt:2: conductor Fresnel"));
    EXPECT_NO_THROW(parse("WorldBegin\nLightSource \"point\"\nMaterial \"conductor\" \"rgb eta\" [2 2 1] \"rgb k\" [0 1 0] "
                          "\"float roughness\" 0.2\n"
                          "Shape \"sphere\"\n",
                          LoadOptions{true}));
    EXPECT_THROW(parse("WorldBegin\nMaterial \"conductor\" \"rgb eta\" [0 2 1] \"rgb k\" [0 1 0]\n"), Error);
    EXPECT_THROW(parse("WorldBegin\nMaterial \"conductor\" \"rgb eta\" [1 2 1] \"rgb k\" [0 -1 0]\n"), Error);
    // "reflectance" r: pbrt's eta 1, k = 2√r/√(1 − r), whose normal incidence is r again.
    Material r = materialOf("Material \"conductor\" \"rgb reflectance\" [0.5 0.25 0.04]");
    for (int c = 0; c < 3; ++c) {
        EXPECT_FLOAT_EQ(r.eta[c], 1.0f);
        const float k2 = r.k[c] * r.k[c];
        EXPECT_NEAR(k2 / (4.0f + k2), r.specular[c], 1e-6f) << c;
    }
}

// pbrt-v4's named spectra are its measured tables, not kdar's own numbers:
// at 630 nm, the line between the two rows of pbrt-v4's spectrum.cpp around
// it, quoted here (Au_eta, Au_k at 619.920898 and 635.816284 nm).
TEST(PbrtMaterials, NamedMetalSpectraArePbrtsMeasuredTables) {
    auto at630 = [](double v0, double v1) { return v0 + (630.0 - 619.920898) / (635.816284 - 619.920898) * (v1 - v0); };
    EXPECT_NEAR(pbrt::piecewiseLinear(pbrt::namedSpectrumPairs("metal-Au-eta"))(630.0), at630(0.194000, 0.177750), 1e-9);
    EXPECT_NEAR(pbrt::piecewiseLinear(pbrt::namedSpectrumPairs("metal-Au-k"))(630.0), at630(3.060000, 3.070000), 1e-9);
    // A named spectrum in another role is converted by that role, not recorded.
    Scene r;
    Material tinted = materialOf("Material \"diffuse\" \"spectrum reflectance\" \"metal-Ag-eta\"", &r);
    EXPECT_GT(tinted.reflectance.x, 0.1f);  // silver's eta is 0.12 … 0.2 over the visible range
    EXPECT_LT(tinted.reflectance.x, 0.2f);
    EXPECT_TRUE(r.approximations.empty()) << r.approximations.front();
}

// The film's response to a conductor of spectra (eta(λ), k(λ)) under white
// (D65) light, channel c at incidence cosine mu: the RGB of the spectrum
// F(mu, λ), with its own complex Fresnel term (not kdar's).
double filmChannel(const std::string& metal, double mu, int c) {
    auto held = [](const std::string& name) {
        const std::vector<double> p = pbrt::namedSpectrumPairs(name);
        const pbrt::SpectrumFn f = pbrt::piecewiseLinear(p);
        const double lo = p.front(), hi = p[p.size() - 2];
        return [f, lo, hi](double l) { return f(std::min(std::max(l, lo), hi)); };
    };
    const auto eta = held("metal-" + metal + "-eta"), k = held("metal-" + metal + "-k");
    const glm::vec3 rgb = pbrt::reflectanceRgb([&](double l) {
        const std::complex<double> n(eta(l), k(l));
        const std::complex<double> cosT = std::sqrt(1.0 - (1.0 - mu * mu) / (n * n));
        const double rs = std::norm((mu - n * cosT) / (mu + n * cosT)), rp = std::norm((n * mu - cosT) / (n * mu + cosT));
        return 0.5 * (rs + rp);
    });
    return std::min(1.0, double(rgb[c]));
}

// A conductor of pbrt's metal spectra reflects, channel by channel and at
// every angle, what pbrt's film records of it under white light (kdar's
// per-channel index is fitted to that): within 0.005 for copper, silver,
// aluminium and brass, with no record; gold's red lies outside the sRGB gamut
// (1.02 at normal incidence), so its fit is recorded with its error. The
// spectra taken at 630/532/465 nm instead were off by 0.03 for copper.
TEST(PbrtMaterials, SpectralConductorsReflectWhatPbrtsFilmRecords) {
    for (const char* metal : {"Cu", "Ag", "Al", "CuZn", "Au"}) {
        SCOPED_TRACE(metal);
        Scene s;
        const std::string m(metal);
        Material mat = materialOf("Material \"conductor\" \"spectrum eta\" \"metal-" + m + "-eta\" \"spectrum k\" \"metal-" +
                                      m + "-k\"",
                                  &s);
        double worst = 0.0;
        for (double mu : {1.0, 0.8, 0.5, 0.3, 0.1, 0.02})
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::fabs(double(shader::trFrComplex(float(mu), mat.eta[c], mat.k[c])) -
                                                  filmChannel(m, mu, c)));
        if (m == "Au") {
            EXPECT_LT(worst, 0.03);
            EXPECT_TRUE(hasApproximation(s, "fitted per channel to pbrt's film response")) << s.approximations.size();
        } else {
            EXPECT_LT(worst, 0.005);
            EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
        }
    }
    // pbrt-v4's default conductor is copper's spectra, fitted the same way.
    Scene d;
    Material copper = materialOf("Material \"conductor\"", &d);
    EXPECT_NEAR(shader::trFrComplex(1.0f, copper.eta.x, copper.k.x), filmChannel("Cu", 1.0, 0), 0.005);
    EXPECT_GT(copper.specular.x, copper.specular.z);
    EXPECT_TRUE(d.approximations.empty()) << d.approximations.front();
    // A spectrum beside an rgb colour has no spectrum to join: taken at the
    // channel wavelengths, and recorded.
    Scene mixed;
    materialOf("Material \"conductor\" \"spectrum eta\" \"metal-Cu-eta\" \"rgb k\" [3 2 1]", &mixed);
    EXPECT_TRUE(hasApproximation(mixed, "taken at 630/532/465 nm beside an rgb colour"));
}

// Each of pbrt-v4's glasses at the helium d line (587.56 nm) is Schott's
// catalogue index nd, which is independent of pbrt's tables.
TEST(PbrtMaterials, NamedGlassesMatchTheirCatalogueIndex) {
    const std::pair<const char*, double> nd[] = {
        {"glass-BK7", 1.51680},  {"glass-BAF10", 1.67003}, {"glass-FK51A", 1.48656}, {"glass-LASF9", 1.85025},
        {"glass-F5", 1.67271},   {"glass-F10", 1.72828},   {"glass-F11", 1.78472},
    };
    for (const auto& [name, index] : nd) {
        const std::vector<double> pairs = pbrt::namedSpectrumPairs(name);
        ASSERT_FALSE(pairs.empty()) << name;
        EXPECT_NEAR(pbrt::piecewiseLinear(pairs)(587.56), index, 1e-4) << name;
    }
    // A dielectric takes its index at each channel's wavelength (630, 532, 465
    // nm; the tracer disperses them): N-BK7's Sellmeier formula there (Schott's
    // coefficients, λ in µm), with nothing recorded; a coat too.
    auto bk7 = [](double um) {
        const double l2 = um * um;
        return std::sqrt(1.0 + 1.03961212 * l2 / (l2 - 0.00600069867) + 0.231792344 * l2 / (l2 - 0.0200179144) +
                         1.01046945 * l2 / (l2 - 103.560653));
    };
    Scene s;
    Material glass = materialOf("Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"", &s);
    EXPECT_NEAR(glass.ior, bk7(0.532), 2e-5);
    // pbrt's table is linear between samples ~22 nm apart: 3.3e-5 off the
    // formula at 465 nm, where the curve bends most.
    EXPECT_NEAR(glass.iorRgb.x, bk7(0.630), 2e-5);
    EXPECT_NEAR(glass.iorRgb.y, bk7(0.532), 2e-5);
    EXPECT_NEAR(glass.iorRgb.z, bk7(0.465), 5e-5);
    EXPECT_FALSE(hasApproximation(s, "dispersion")) << s.approximations.front();
    Scene coated;
    Material coat = materialOf("Material \"coateddiffuse\" \"spectrum eta\" \"glass-BK7\"", &coated);
    EXPECT_NEAR(coat.ior, bk7(0.532), 2e-5);
    EXPECT_NEAR(coat.iorRgb.x, bk7(0.630), 2e-5);
    EXPECT_NEAR(coat.iorRgb.z, bk7(0.465), 5e-5);
    EXPECT_TRUE(coated.approximations.empty()) << coated.approximations.front();
}

// Every named spectrum is a table kdar can use as an index: increasing
// wavelengths over kdar's channel wavelengths (465 … 630 nm, where a
// piecewise-linear spectrum is not yet its zero outside), values finite and >= 0.
TEST(PbrtMaterials, EveryNamedSpectrumCoversTheChannelWavelengths) {
    const std::vector<std::string> names = pbrt::namedSpectrumNames();
    EXPECT_EQ(names.size(), 21u);  // pbrt-v4's 14 metal and 7 glass names
    for (const std::string& name : names) {
        const std::vector<double> p = pbrt::namedSpectrumPairs(name);
        ASSERT_GE(p.size(), 4u) << name;
        ASSERT_EQ(p.size() % 2, 0u) << name;
        EXPECT_LT(p.front(), 465.0) << name;
        EXPECT_GT(p[p.size() - 2], 630.0) << name;
        for (size_t i = 0; i < p.size(); i += 2) {
            if (i > 0) {
                EXPECT_GT(p[i], p[i - 2]) << name;
            }
            EXPECT_TRUE(std::isfinite(p[i + 1]) && p[i + 1] >= 0.0) << name << " at " << p[i];
        }
    }
    // A misspelt name is an error that offers the right one.
    try {
        parse("WorldBegin\nMaterial \"dielectric\" \"spectrum eta\" \"glass-BK-7\"\n");
        ADD_FAILURE() << "a misspelt named spectrum was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("did you mean 'glass-BK7'"), std::string::npos) << e.what();
    }
    // The suggestion fits the parameter: an eta's is an eta.
    try {
        parse("WorldBegin\nMaterial \"conductor\" \"spectrum eta\" \"metal-Au-n\" \"spectrum k\" \"metal-Au-k\"\n");
        ADD_FAILURE() << "an incomplete named spectrum was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("did you mean 'metal-Au-eta'"), std::string::npos) << e.what();
    }
    // A standard illuminant's too (names compare without case).
    try {
        parse("WorldBegin\nLightSource \"point\" \"spectrum I\" \"stdillum-d66\"\n");
        ADD_FAILURE() << "a misspelt illuminant was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("did you mean 'stdillum-D65'"), std::string::npos) << e.what();
    }
}

TEST(PbrtMaterials, SampledSpectraAreInterpolated) {
    // eta flat 1.5, k flat 0 over the whole visible range → F0 = (0.5/2.5)^2 = 0.04 on every channel.
    Material m = materialOf("Material \"conductor\" \"spectrum eta\" [360 1.5 830 1.5] \"spectrum k\" [360 0 830 0]");
    expectNear(m.specular, {0.04f, 0.04f, 0.04f}, 2e-4f);
    // A flat reflectance is that grey under D65 (white is (1, 1, 1) in kdar's linear sRGB).
    Scene flat;
    Material g = materialOf("Material \"diffuse\" \"spectrum reflectance\" [360 0.5 830 0.5]", &flat);
    expectNear(g.reflectance, {0.5f, 0.5f, 0.5f}, 2e-3f);
    EXPECT_TRUE(flat.approximations.empty()) << flat.approximations.front();
    // A ramp 0 at 400 nm → 1 at 700 nm (zero outside, as pbrt's piecewise-linear
    // spectra): red above green above blue, its luminance the ramp at the
    // luminous centroid of D65·ȳ (about 560 nm: 0.53).
    Material r = materialOf("Material \"diffuse\" \"spectrum reflectance\" [400 0 700 1]");
    EXPECT_GT(r.reflectance.x, r.reflectance.y);
    EXPECT_GT(r.reflectance.y, r.reflectance.z);
    EXPECT_NEAR(0.2126f * r.reflectance.x + 0.7152f * r.reflectance.y + 0.0722f * r.reflectance.z, 0.53f, 0.015f);
}
TEST(PbrtMaterials, CoatedDiffuse) {
    Material m = materialOf("Material \"coateddiffuse\" \"rgb reflectance\" [0.1 0.5 0.9] \"float roughness\" 0.04");
    EXPECT_EQ(m.kind, MaterialKind::CoatedDiffuse);
    expectNear(m.reflectance, {0.1f, 0.5f, 0.9f});
    EXPECT_NEAR(m.roughness, 0.2f, 1e-6f);
    expectNear(m.specular, {0.04f, 0.04f, 0.04f});  // eta 1.5 by default
    Material e = materialOf("Material \"coateddiffuse\" \"float eta\" 2");
    expectNear(e.specular, glm::vec3(1.0f / 9.0f));
    EXPECT_FLOAT_EQ(e.ior, 2.0f);
    EXPECT_TRUE(e.smooth) << "pbrt's default roughness 0: a smooth coat";
    // The layer's own parameters, the medium between the layers, and bad values refused.
    Scene s;
    Material l = materialOf("Material \"coateddiffuse\" \"float thickness\" 0.2 \"integer maxdepth\" 30 "
                            "\"integer nsamples\" 4 \"rgb albedo\" [0.5 0.5 0.5] \"float g\" 0.3",
                            &s);
    EXPECT_FLOAT_EQ(l.thickness, 0.2f);
    EXPECT_EQ(l.layerMaxDepth, 30);
    EXPECT_EQ(l.layerSamples, 4);
    expectNear(l.albedo, glm::vec3(0.5f));
    EXPECT_FLOAT_EQ(l.g, 0.3f);
    EXPECT_TRUE(s.approximations.empty()) << "pbrt's medium, simulated: " << s.approximations.front();
    Scene clamped;
    const Material c = materialOf("Material \"coateddiffuse\" \"rgb albedo\" [0.5 0.5 0.5] \"float g\" -1", &clamped);
    EXPECT_FLOAT_EQ(c.g, -0.99f);
    EXPECT_TRUE(hasApproximation(clamped, "'g' -1 clamped to -0.99"));
    EXPECT_FLOAT_EQ(materialOf("Material \"coateddiffuse\" \"float g\" 1.5").g, 0.99f) << "pbrt clamps, not refuses";
    for (const char* bad : {"\"float thickness\" -1", "\"integer maxdepth\" -1", "\"integer nsamples\" 0",
                            "\"integer nsamples\" 100000", "\"float g\" nan"}) {
        try {
            materialOf(std::string("Material \"coateddiffuse\" ") + bad);
            ADD_FAILURE() << bad << " accepted";
        } catch (const Error& err) {
            EXPECT_NE(std::string(err.what()).find("mat.pbrt:2:"), std::string::npos) << err.what();
        }
    }
}

// pbrt-v4's dielectric: index "eta" (default 1.5), smooth below alpha 1e-3 or
// at index 1, rough above; a spectral index is taken at 532 nm (recorded).
TEST(PbrtMaterials, DielectricIsGlassOfItsIndex) {
    Scene s;
    Material m = materialOf("Material \"dielectric\" \"float eta\" 1.33", &s);
    EXPECT_EQ(m.kind, MaterialKind::Dielectric);
    EXPECT_FLOAT_EQ(m.ior, 1.33f);
    EXPECT_TRUE(m.smooth) << "pbrt's default roughness 0 is smooth glass";
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
    EXPECT_FLOAT_EQ(materialOf("Material \"dielectric\"").ior, 1.5f) << "pbrt's default";
    m = materialOf("Material \"dielectric\" \"float roughness\" 0.09");
    EXPECT_FALSE(m.smooth);
    EXPECT_FLOAT_EQ(m.roughness, 0.3f) << "remapped to sqrt(0.09)";
    EXPECT_TRUE(materialOf("Material \"dielectric\" \"float eta\" 1 \"float roughness\" 0.5").smooth)
        << "index-matched: only passes light on";
    m = materialOf("Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"", &s);
    EXPECT_NEAR(m.ior, 1.52f, 0.01f);
    EXPECT_GT(m.iorRgb.z, m.iorRgb.y) << "normal dispersion: blue refracts more";
    EXPECT_GT(m.iorRgb.y, m.iorRgb.x);
    EXPECT_TRUE(s.approximations.empty()) << "dispersion is rendered: " << s.approximations.front();
    // Strict loading accepts what kdar renders exactly.
    EXPECT_NO_THROW(parse("WorldBegin\nMaterial \"dielectric\"\nShape \"sphere\"\nLightSource \"point\"\n",
                          LoadOptions{true}));
    for (const char* bad : {"0", "-1.5", "1e9"}) {
        try {
            parse(std::string("WorldBegin\nMaterial \"dielectric\" \"float eta\" ") + bad + "\n");
            FAIL() << "eta " << bad << " accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("mat.pbrt:2:"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("eta"), std::string::npos) << e.what();
        }
    }
}

TEST(PbrtMaterials, ThinDielectricIsASpecularSlab) {
    const Material m = materialOf("Material \"thindielectric\" \"float eta\" 1.33");
    EXPECT_EQ(m.kind, MaterialKind::ThinDielectric);
    EXPECT_FLOAT_EQ(m.ior, 1.33f);
    EXPECT_TRUE(m.smooth);
}

// pbrt-v4's diffusetransmission: reflectance and transmittance (defaults 0.25)
// times "scale".
TEST(PbrtMaterials, DiffuseTransmissionHasBothAlbedos) {
    Material m = materialOf("Material \"diffusetransmission\"");
    EXPECT_EQ(m.kind, MaterialKind::DiffuseTransmission);
    expectNear(m.reflectance, glm::vec3(0.25f));
    expectNear(m.transmittance, glm::vec3(0.25f));
    m = materialOf("Material \"diffusetransmission\" \"rgb reflectance\" [0.1 0.2 0.3] \"rgb transmittance\" "
                   "[0.4 0.5 0.6] \"float scale\" 0.5");
    expectNear(m.reflectance, glm::vec3(0.05f, 0.1f, 0.15f));
    expectNear(m.transmittance, glm::vec3(0.2f, 0.25f, 0.3f));
}

// pbrt-v4's coatedconductor: the conductor's index relative to the coat's,
// two roughnesses; recorded as kdar's layered approximation.
TEST(PbrtMaterials, CoatedConductorHasACoatAndABase) {
    Scene s;
    Material m = materialOf("Material \"coatedconductor\" \"float interface.eta\" 1.25 \"rgb conductor.eta\" "
                            "[0.2 0.4 1.5] \"rgb conductor.k\" [3 2.5 2] \"float interface.roughness\" 0.04 "
                            "\"float conductor.roughness\" 0.25",
                            &s);
    EXPECT_EQ(m.kind, MaterialKind::CoatedConductor);
    EXPECT_FLOAT_EQ(m.ior, 1.25f);
    expectNear(m.eta, glm::vec3(0.2f, 0.4f, 1.5f) / 1.25f);
    expectNear(m.k, glm::vec3(3.0f, 2.5f, 2.0f) / 1.25f);
    EXPECT_FLOAT_EQ(m.roughness, 0.2f);
    EXPECT_FLOAT_EQ(m.baseRoughness, 0.5f);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();  // pbrt's layered BSDF, not an approximation
    EXPECT_FALSE(m.smooth);
    EXPECT_FALSE(m.baseSmooth);
    EXPECT_FLOAT_EQ(m.thickness, 0.01f);  // pbrt's defaults
    EXPECT_EQ(m.layerMaxDepth, 10);
    EXPECT_EQ(m.layerSamples, 1);
    m = materialOf("Material \"coatedconductor\" \"rgb reflectance\" [0.5 0.5 0.5]");
    expectNear(m.eta, glm::vec3(1.0f / 1.5f));
    expectNear(m.k, glm::vec3(2.0f * std::sqrt(0.5f) / std::sqrt(0.5f) / 1.5f));
}

// pbrt-v4's mix: two named materials (forward references allowed) and the
// second's share "amount"; cycles and nesting beyond kdar's limit are refused.
TEST(PbrtMaterials, MixNamesTwoMaterials) {
    Scene s = parse(R"(WorldBegin
MakeNamedMaterial "m" "string type" "mix" "string materials" ["red" "glass"] "float amount" 0.25
MakeNamedMaterial "red" "string type" "diffuse" "rgb reflectance" [0.8 0 0]
MakeNamedMaterial "glass" "string type" "dielectric"
NamedMaterial "m"
Shape "sphere"
LightSource "point"
)");
    const Material& m = s.materials.at(s.shapes.at(0).material);
    ASSERT_EQ(m.kind, MaterialKind::Mix);
    EXPECT_FLOAT_EQ(m.mixAmount, 0.25f);
    EXPECT_EQ(s.materials.at(m.mixA).name, "red");
    EXPECT_EQ(s.materials.at(m.mixA).kind, MaterialKind::Diffuse);
    EXPECT_EQ(s.materials.at(m.mixB).kind, MaterialKind::Dielectric);
    const auto refused = [](const std::string& text, const std::string& want) {
        try {
            parse("WorldBegin\n" + text);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
        }
    };
    refused("MakeNamedMaterial \"a\" \"string type\" \"mix\" \"string materials\" [\"b\" \"b\"]\n"
            "MakeNamedMaterial \"b\" \"string type\" \"mix\" \"string materials\" [\"a\" \"a\"]\n",
            "mat.pbrt:3:23: mix material \"b\" contains itself");  // b's slot comes first: a names it before a is stored
    refused("MakeNamedMaterial \"a\" \"string type\" \"mix\" \"string materials\" [\"a\" \"a\"]\n",
            "contains itself");
    refused("Material \"mix\" \"string materials\" [\"x\"]\n", "exactly two");
    refused("Material \"mix\" \"string materials\" [\"x\" \"y\"]\n", "unknown material \"x\"");
    std::string chain = "MakeNamedMaterial \"m0\" \"string type\" \"diffuse\"\n";
    for (int i = 1; i <= kMaxMixDepth + 1; ++i)
        chain += "MakeNamedMaterial \"m" + std::to_string(i) + "\" \"string type\" \"mix\" \"string materials\" [\"m" +
                 std::to_string(i - 1) + "\" \"m0\"]\n";
    refused(chain, "nests 9 mix materials");
}

TEST(PbrtMaterials, NamedMaterialsAreSharedAndSelected) {
    Scene s = parse(R"(WorldBegin
MakeNamedMaterial "red" "string type" "diffuse" "rgb reflectance" [0.8 0 0]
MakeNamedMaterial "steel" "string type" "conductor" "rgb reflectance" [0.6 0.6 0.6] "float roughness" 0.01
NamedMaterial "steel"
Shape "sphere"
NamedMaterial "red"
Shape "sphere"
Shape "sphere"
)");
    ASSERT_EQ(s.shapes.size(), 3u);
    const Material& a = s.materials[s.shapes[0].material];
    const Material& b = s.materials[s.shapes[1].material];
    EXPECT_EQ(a.kind, MaterialKind::Conductor);
    EXPECT_EQ(a.name, "steel");
    EXPECT_EQ(b.kind, MaterialKind::Diffuse);
    EXPECT_EQ(b.name, "red");
    EXPECT_EQ(s.shapes[1].material, s.shapes[2].material);
    EXPECT_EQ(s.materials.size(), 3u);  // default + two named
}

TEST(PbrtMaterials, BlackbodyEmissionIsPlancksLawAtLuminanceOne) {
    struct Locus {
        double T, x, y;
    };
    for (const Locus& l : {Locus{2856.0, 0.44757, 0.40745}, Locus{6500.0, 0.3135, 0.3236}}) {
        Scene s = parse("WorldBegin\nLightSource \"infinite\" \"blackbody L\" [" + std::to_string(l.T) +
                        "] \"float scale\" 2\n");
        ASSERT_EQ(s.lights.size(), 1u);
        EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
        const glm::dvec3 rgb(s.lights[0].radiance);
        // linear sRGB → XYZ (IEC 61966-2-1), whose Y row is Rec. 709's luminance.
        const glm::dvec3 xyz(0.4124564 * rgb.x + 0.3575761 * rgb.y + 0.1804375 * rgb.z,
                             0.2126729 * rgb.x + 0.7151522 * rgb.y + 0.0721750 * rgb.z,
                             0.0193339 * rgb.x + 0.1191920 * rgb.y + 0.9503041 * rgb.z);
        EXPECT_NEAR(xyz.y, 2.0, 2e-3) << l.T;
        EXPECT_NEAR(xyz.x / (xyz.x + xyz.y + xyz.z), l.x, 1e-3) << l.T;
        EXPECT_NEAR(xyz.y / (xyz.x + xyz.y + xyz.z), l.y, 1e-3) << l.T;
    }
    // pbrt's standard illuminants: D65 is the colour space's white, A is a 2856 K blackbody.
    expectNear(parse("WorldBegin\nLightSource \"infinite\" \"spectrum L\" \"stdillum-D65\"\n").lights[0].radiance,
               {1.0f, 1.0f, 1.0f}, 3e-3f);
    const glm::vec3 a = parse("WorldBegin\nLightSource \"infinite\" \"spectrum L\" \"stdillum-A\"\n").lights[0].radiance;
    const glm::vec3 bb = parse("WorldBegin\nLightSource \"infinite\" \"blackbody L\" [2856]\n").lights[0].radiance;
    expectNear(a, bb, 3e-3f);
    EXPECT_THROW(parse("WorldBegin\nLightSource \"infinite\" \"spectrum L\" \"stdillum-Q7\"\n"), Error);
    // A line 2 nm wide is seen (pbrt sums its tables every 1 nm): green, and
    // outside the sRGB gamut, so clamped into it (recorded; its luminance then
    // a little above 1).
    const Scene lineScene = parse("WorldBegin\nLightSource \"infinite\" \"spectrum L\" [551 1 553 1]\n");
    const glm::vec3 line = lineScene.lights[0].radiance;
    EXPECT_NEAR(0.2126729f * line.x + 0.7151522f * line.y + 0.0721750f * line.z, 1.0f, 0.05f);
    EXPECT_GT(line.y, line.x);
    EXPECT_GT(line.y, line.z);
    EXPECT_TRUE(hasApproximation(lineScene, "outside the sRGB gamut"));
    // An index is no colour: a constant one is exactly itself, without a dispersion record.
    Scene glass;
    EXPECT_EQ(materialOf("Material \"dielectric\" \"spectrum eta\" [400 1.5 700 1.5]", &glass).ior, 1.5f);
    EXPECT_TRUE(glass.approximations.empty()) << glass.approximations.front();
    // A warm lamp is redder than daylight.
    const glm::vec3 warm = parse("WorldBegin\nLightSource \"infinite\" \"blackbody L\" [2700]\n").lights[0].radiance;
    EXPECT_GT(warm.x, warm.z);
    EXPECT_THROW(parse("WorldBegin\nLightSource \"infinite\" \"blackbody L\" [-5]\n"), Error);
    EXPECT_THROW(parse("WorldBegin\nLightSource \"infinite\" \"blackbody L\" [1e20]\n"), Error);
    // A sampled emission spectrum is normalized the same way: a constant 10
    // emits luminance 1 × scale, in the colour of equal energy (redder than
    // D65's white).
    const Scene ten = parse("WorldBegin\nLightSource \"infinite\" \"spectrum L\" [400 10 700 10] \"float scale\" 3\n");
    const glm::vec3 e = ten.lights[0].radiance;
    EXPECT_NEAR(0.2126729f * e.x + 0.7151522f * e.y + 0.0721750f * e.z, 3.0f, 3e-3f);
    EXPECT_GT(e.x, e.y);
    EXPECT_GT(e.y, e.z);
    // ... while rgb is used as written.
    expectNear(parse("WorldBegin\nLightSource \"infinite\" \"rgb L\" [10 10 10]\n").lights[0].radiance, {10, 10, 10});
    EXPECT_THROW(parse("WorldBegin\nLightSource \"infinite\" \"blackbody L\" [6500 2]\n"), Error);
}

// A spectrum file (.spd: wavelength/value pairs, '#' comments) relative to the
// scene, converted like inline pairs; a malformed or missing one is an error
// naming the file and what is wrong.
TEST(PbrtMaterials, SpectrumFilesAreReadBesideTheScene) {
    kdar::test::TempDir dir("kdar-spd");
    std::ofstream(dir.file("eta.spd")) << "# wavelength value\n400 0.1\n500 0.5 # green\n700 0.9\n";
    std::ofstream(dir.file("odd.spd")) << "400 0.1 500\n";
    std::ofstream(dir.file("down.spd")) << "500 0.1 400 0.2\n";
    auto scene = [&](const std::string& file) {
        return parseSceneString("WorldBegin\nLightSource \"point\"\nMaterial \"conductor\" \"spectrum eta\" \"" + file +
                                    "\" \"rgb k\" [1 2 1]\nShape \"sphere\"\n",
                                dir.file("s.pbrt"));
    };
    const Scene s = scene("eta.spd");
    const Material& m = s.materials.at(s.shapes.at(0).material);
    // An index is taken at kdar's channel wavelengths 630/532/465 nm (recorded),
    // the file exactly as the same pairs written inline.
    expectNear(m.eta, {0.5f + 0.4f * 0.65f, 0.5f + 0.4f * 0.16f, 0.1f + 0.4f * 0.65f});
    const Material inline_ = materialOf("Material \"conductor\" \"spectrum eta\" [400 0.1 500 0.5 700 0.9] \"rgb k\" [1 2 1]");
    EXPECT_EQ(m.eta, inline_.eta);
    EXPECT_TRUE(hasApproximation(s, "taken at 630/532/465 nm beside an rgb colour"));
    EXPECT_EQ(s.inputFiles.back(), dir.file("eta.spd")) << "the reference cache keys on it";
    auto error = [&](const std::string& file) -> std::string {
        try {
            scene(file);
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(error("odd.spd").find("odd count"), std::string::npos) << error("odd.spd");
    EXPECT_NE(error("down.spd").find("wavelengths must increase"), std::string::npos) << error("down.spd");
    EXPECT_NE(error("none.spd").find("none.spd"), std::string::npos) << error("none.spd");
}

// Textured roughness: a float texture of alpha, pbrt's remap (alpha = √r) as
// a square-root op on top, u and v averaged by a mix op (recorded), the
// clamps recorded unless no value the texture can take is clamped.
TEST(PbrtMaterials, TexturedRoughnessIsATextureOfAlpha) {
    Scene s;
    const std::string quarter = "Texture \"r\" \"float\" \"constant\" \"float value\" 0.25\n";
    Material m = materialOf(quarter + "Material \"conductor\" \"texture roughness\" \"r\"", &s);
    ASSERT_GE(m.roughnessTexture, 0);
    const Texture& alpha = s.textures.at(size_t(m.roughnessTexture));
    EXPECT_EQ(alpha.kind, TextureKind::Sqrt);
    EXPECT_EQ(s.textures.at(size_t(alpha.a)).name, "r");
    EXPECT_FALSE(m.smooth) << "decided per hit";
    EXPECT_TRUE(s.approximations.empty()) << "alpha 0.5 is not clamped: " << s.approximations.front();

    Material raw = materialOf(quarter + "Material \"dielectric\" \"texture roughness\" \"r\" \"bool remaproughness\" false", &s);
    ASSERT_GE(raw.roughnessTexture, 0);
    EXPECT_EQ(s.textures.at(size_t(raw.roughnessTexture)).name, "r");
    EXPECT_EQ(s.textures.at(size_t(raw.roughnessTexture)).kind, TextureKind::Constant) << "no remap: the texture itself";

    // Values 0 (smooth, as pbrt's), 0.01 (alpha 0.1) and 1.5e-6 (alpha 0.0012,
    // just rough): nothing clamped; 4 (alpha 2) is, to 1.
    materialOf("Texture \"c\" \"float\" \"checkerboard\" \"float tex1\" 0 \"float tex2\" 0.01\n"
               "Material \"conductor\" \"texture roughness\" \"c\"", &s);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
    materialOf("Texture \"c\" \"float\" \"checkerboard\" \"float tex1\" 0 \"float tex2\" 1.5e-6\n"
               "Material \"conductor\" \"texture roughness\" \"c\"", &s);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
    materialOf("Texture \"c\" \"float\" \"checkerboard\" \"float tex1\" 0 \"float tex2\" 4\n"
               "Material \"conductor\" \"texture roughness\" \"c\"", &s);
    EXPECT_TRUE(hasApproximation(s, "textured roughness alpha 2 clamped to 1"));
    materialOf("Texture \"i\" \"float\" \"imagemap\" \"string filename\" \"r.exr\"\n"
               "Material \"conductor\" \"texture roughness\" \"i\"", &s);
    EXPECT_TRUE(hasApproximation(s, "textured roughness")) << "an image's values are not known to the parser";

    // A roughness known to be negative is refused, as a given one is.
    try {
        materialOf("Texture \"n\" \"float\" \"scale\" \"float tex\" 0.3 \"float scale\" -1\n"
                   "Material \"dielectric\" \"texture roughness\" \"n\"");
        ADD_FAILURE() << "a negative roughness accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("roughness must be >= 0 (the texture takes -0.3)"), std::string::npos)
            << e.what();
    }

    // uroughness and vroughness: a texture beside a number, averaged.
    Material uv = materialOf(quarter + "Material \"coateddiffuse\" \"texture uroughness\" \"r\" \"float vroughness\" 0.09", &s);
    ASSERT_GE(uv.roughnessTexture, 0);
    const Texture& root = s.textures.at(size_t(uv.roughnessTexture));
    ASSERT_EQ(root.kind, TextureKind::Sqrt);
    const Texture& mean = s.textures.at(size_t(root.a));
    ASSERT_EQ(mean.kind, TextureKind::Mix);
    EXPECT_EQ(s.textures.at(size_t(mean.b)).value.x, 0.09f);
    EXPECT_EQ(s.textures.at(size_t(mean.amount)).value.x, 0.5f);
    EXPECT_TRUE(hasApproximation(s, "anisotropic roughness averaged"));

    // A coated conductor's two layers; an index-matched dielectric is smooth whatever its roughness.
    Material cc = materialOf(quarter + "Material \"coatedconductor\" \"texture conductor.roughness\" \"r\"", &s);
    EXPECT_LT(cc.roughnessTexture, 0);
    EXPECT_GE(cc.baseRoughnessTexture, 0);
    EXPECT_TRUE(cc.smooth) << "the coat's roughness: pbrt's default 0";
    Material matched = materialOf(quarter + "Material \"dielectric\" \"float eta\" 1 \"texture roughness\" \"r\"");
    EXPECT_TRUE(matched.smooth);
    EXPECT_LT(matched.roughnessTexture, 0);
}

// A textured uroughness ≠ vroughness on a conductor or a dielectric stays two
// textures of alpha (u's in roughnessTexture, v's in vRoughnessTexture), each
// remapped, nothing averaged or recorded where no value is clamped; equal ones
// are one; a coat's pair is still averaged (the test above).
TEST(PbrtMaterials, ATexturedRoughnessPairStaysTwoAlphasOnConductorsAndDielectrics) {
    const std::string tex = "Texture \"r\" \"float\" \"constant\" \"float value\" 0.25\n"
                            "Texture \"c\" \"float\" \"checkerboard\" \"float tex1\" 0.01 \"float tex2\" 0.04\n";
    for (const char* type : {"conductor", "dielectric"}) {
        Scene s;
        Material m = materialOf(tex + "Material \"" + type + "\" \"texture uroughness\" \"r\" \"texture vroughness\" \"c\"", &s);
        ASSERT_GE(m.roughnessTexture, 0) << type;
        ASSERT_GE(m.vRoughnessTexture, 0) << type;
        const Texture& u = s.textures.at(size_t(m.roughnessTexture));
        const Texture& v = s.textures.at(size_t(m.vRoughnessTexture));
        ASSERT_EQ(u.kind, TextureKind::Sqrt);
        ASSERT_EQ(v.kind, TextureKind::Sqrt);
        EXPECT_EQ(s.textures.at(size_t(u.a)).name, "r");
        EXPECT_EQ(s.textures.at(size_t(v.a)).name, "c");
        EXPECT_FALSE(m.smooth) << "decided per hit";
        EXPECT_TRUE(s.approximations.empty()) << type << ": " << s.approximations.front();
        // A number beside a texture is a constant texture of it.
        Material n = materialOf(tex + "Material \"" + type + "\" \"texture uroughness\" \"c\" \"float vroughness\" 0.09", &s);
        ASSERT_GE(n.vRoughnessTexture, 0) << type;
        EXPECT_EQ(s.textures.at(size_t(s.textures.at(size_t(n.vRoughnessTexture)).a)).value.x, 0.09f);
        EXPECT_TRUE(s.approximations.empty()) << type << ": " << s.approximations.front();
        Material same = materialOf(tex + "Material \"" + type + "\" \"texture uroughness\" \"r\" \"texture vroughness\" \"r\"", &s);
        EXPECT_GE(same.roughnessTexture, 0);
        EXPECT_LT(same.vRoughnessTexture, 0) << type << ": the same texture twice is isotropic";
    }
    // One alpha of the pair below the lobe's least (u 0: alpha 0) where the other is rough: raised, recorded.
    Scene low;
    materialOf("Texture \"z\" \"float\" \"constant\" \"float value\" 0\n"
               "Material \"conductor\" \"texture uroughness\" \"z\" \"float vroughness\" 0.09", &low);
    EXPECT_TRUE(hasApproximation(low, "is raised to it where the other is not")) << (low.approximations.empty() ? "" : low.approximations.front());
}

// A conductor's reflectance and a mix's amount as textures.
TEST(PbrtMaterials, ConductorReflectanceAndMixAmountTakeTextures) {
    Scene s;
    Material c = materialOf("Texture \"t\" \"spectrum\" \"constant\" \"rgb value\" [0.5 0.6 0.7]\n"
                            "Material \"coatedconductor\" \"texture reflectance\" \"t\" \"float interface.eta\" 2",
                            &s);
    ASSERT_GE(c.reflectanceTexture, 0);
    EXPECT_EQ(s.textures.at(size_t(c.reflectanceTexture)).name, "t");
    expectNear(c.eta, glm::vec3(0.5f));  // 1 relative to the coat of index 2
    Scene mix = parse(R"(WorldBegin
Texture "a" "float" "constant" "float value" 0.3
MakeNamedMaterial "red" "string type" "diffuse" "rgb reflectance" [0.8 0 0]
MakeNamedMaterial "glass" "string type" "dielectric"
Material "mix" "string materials" ["red" "glass"] "texture amount" "a"
Shape "sphere"
LightSource "point"
)");
    const Material& m = mix.materials.at(mix.shapes.at(0).material);
    ASSERT_EQ(m.kind, MaterialKind::Mix);
    ASSERT_GE(m.mixAmountTexture, 0);
    EXPECT_EQ(mix.textures.at(size_t(m.mixAmountTexture)).name, "a");
    EXPECT_EQ(mix.materials.at(m.mixB).kind, MaterialKind::Dielectric);
    EXPECT_TRUE(mix.approximations.empty()) << mix.approximations.front();
}
