// pbrt_real_scenes_test.cpp — what real pbrt-v4 scenes use and kdar's parser
// now accepts or words better: Film "rgb" sensor/crop parameters, Film
// "gbuffer", NamedMaterial before MakeNamedMaterial, the include chain in
// errors, "did you mean" for typos, the no-lights warning, and a record for
// every clamped material value, listed alike by `kdar info` and `kdar render`.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "kdar/error.h"
#include "run_cli.h"
#include "scene/pbrt_parser.h"
#include "scene_errors.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::expectMentions;
using kdar::test::TempDir;

namespace {

const std::string kLight = "LightSource \"point\" \"rgb I\" [1 1 1]\n";
const std::string W = "WorldBegin\n" + kLight;  // lines 1-2 of a world block with a light

Scene parse(const std::string& text, const LoadOptions& o = {}) { return parseSceneString(text, "real.pbrt", o); }

std::string parseError(const std::string& text, const std::string& path = "real.pbrt", const LoadOptions& o = {}) {
    return kdar::test::parseError(text, path, o);
}


// The one approximation mentioning every needle (and how many there were).
std::string approximation(const Scene& s, const std::vector<std::string>& needles) {
    std::string found;
    int n = 0;
    for (const std::string& a : s.approximations) {
        bool all = true;
        for (const std::string& x : needles) all = all && a.find(x) != std::string::npos;
        if (all) found = a, ++n;
    }
    EXPECT_EQ(n, 1) << "approximations mentioning " << needles.front() << ": " << n;
    return found;
}

bool anyApproximation(const Scene& s, const std::string& needle) {
    return std::any_of(s.approximations.begin(), s.approximations.end(),
                       [&](const std::string& a) { return a.find(needle) != std::string::npos; });
}

void writeFile(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

}  // namespace

// ---- Film ----

TEST(PbrtRealScenes, FilmSensorDefaultsArePassThroughAndExact) {
    const Scene s = parse("Film \"rgb\" \"float iso\" 100 \"float whitebalance\" 0 \"string sensor\" \"cie1931\"\n"
                          "  \"float cropwindow\" [0 1 0 1] \"integer xresolution\" 64\n" + W);
    EXPECT_EQ(s.film.width, 64);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
}

TEST(PbrtRealScenes, FilmSensorValuesKdarCannotApplyAreRecordedAtTheParameter) {
    const Scene s = parse("Film \"rgb\" \"integer xresolution\" 200 \"integer yresolution\" 100\n"
                          "  \"float iso\" 400\n"  // applied (FilmIsoAndShutterScaleTheEmittersAsPbrtsSensor)
                          "  \"float whitebalance\" 5000\n"
                          "  \"string sensor\" \"canon_eos_5d_mkiv\"\n"
                          "  \"float maxcomponentvalue\" 10\n"  // applied (max_component_test.cpp)
                          "  \"float cropwindow\" [0.25 0.75 0 0.5]\n" + W);
    EXPECT_EQ(approximation(s, {"'whitebalance' 5000 ignored"}).rfind("real.pbrt:3: ", 0), 0u);
    EXPECT_EQ(approximation(s, {"'sensor' \"canon_eos_5d_mkiv\" ignored"}).rfind("real.pbrt:4: ", 0), 0u);
    EXPECT_EQ(s.film.maxComponentValue, 10.0f);
    for (const std::string& a : s.approximations) EXPECT_EQ(a.find("maxcomponentvalue"), std::string::npos) << a;
    // pbrt's crop of 200x100 by [0.25 0.75 0 0.5]: x 50..150, y 0..50 → 100x50,
    // applied (the image rendered and written), not an approximation.
    EXPECT_EQ(s.film.cropX, 50);
    EXPECT_EQ(s.film.cropY, 0);
    EXPECT_EQ(s.film.renderWidth(), 100);
    EXPECT_EQ(s.film.renderHeight(), 50);
    EXPECT_EQ(s.approximations.size(), 2u);
    // pbrt computes the bounds in float: [0.07 0.6 0.15 0.3] of 100x100 is x 7 … 60,
    // y 16 … 30 (in double 0.07·100 rounds up to 8 and 0.6·100 down to 60).
    const Scene f = parse("Film \"rgb\" \"integer xresolution\" 100 \"integer yresolution\" 100 "
                          "\"float cropwindow\" [0.07 0.6 0.15 0.3]\n" + W);
    EXPECT_EQ(f.film.cropX, 7);
    EXPECT_EQ(f.film.cropY, 16);
    EXPECT_EQ(f.film.renderWidth(), 54);
    EXPECT_EQ(f.film.renderHeight(), 15);
    // A window between pixel centres of a tiny film holds no pixel: an error.
    expectMentions(parseError("Film \"rgb\" \"integer xresolution\" 2 \"float cropwindow\" [0.1 0.2 0 1]\n" + W),
                   {"holds no pixel of the 2x720 film"});
    // With strict loading, the first is an error at its parameter.
    expectMentions(parseError("Film \"rgb\" \"string sensor\" \"canon_eos_5d_mkiv\"\n" + W, "real.pbrt", LoadOptions{true}),
                   {"real.pbrt:1:12:", "sensor", "strict"});
}

// pbrt-v4's other Film parameters: pixelbounds [x0 x1 y0 y1] (pixels, clamped
// to the film, recorded; a crop window beside them wins, as in pbrt),
// savefp16 (kdar writes 32-bit floats: recorded when asked for half), and
// the diagonal (a realistic camera's; accepted for every camera).
TEST(PbrtRealScenes, FilmPixelBoundsSavefp16AndDiagonalAreAccepted) {
    const Scene b = parse("Film \"rgb\" \"integer xresolution\" 200 \"integer yresolution\" 100 "
                          "\"integer pixelbounds\" [50 150 10 60] \"float diagonal\" 50 \"bool savefp16\" false\n" + W);
    EXPECT_EQ(b.film.cropX, 50);
    EXPECT_EQ(b.film.cropY, 10);
    EXPECT_EQ(b.film.renderWidth(), 100);
    EXPECT_EQ(b.film.renderHeight(), 50);
    EXPECT_FLOAT_EQ(b.film.diagonal, 50.0f);
    EXPECT_TRUE(b.approximations.empty()) << b.approximations.front();
    const Scene c = parse("Film \"rgb\" \"integer xresolution\" 200 \"integer yresolution\" 100 "
                          "\"integer pixelbounds\" [-5 150 10 600] \"bool savefp16\" true\n" + W);
    EXPECT_EQ(c.film.cropX, 0);
    EXPECT_EQ(c.film.renderWidth(), 150);
    EXPECT_EQ(c.film.renderHeight(), 90);
    EXPECT_EQ(approximation(c, {"pixelbounds [-5 150 10 600] extend beyond the 200x100 film: clamped"}).rfind("real.pbrt:1:", 0), 0u);
    EXPECT_EQ(approximation(c, {"'savefp16' ignored"}).rfind("real.pbrt:1:", 0), 0u);
    const Scene both = parse("Film \"rgb\" \"integer xresolution\" 200 \"integer yresolution\" 100 "
                             "\"integer pixelbounds\" [0 10 0 10] \"float cropwindow\" [0.25 0.75 0 0.5]\n" + W);
    EXPECT_EQ(both.film.renderWidth(), 100) << "the crop window wins";
    EXPECT_EQ(approximation(both, {"pixelbounds ignored beside a cropwindow"}).rfind("real.pbrt:1:", 0), 0u);
    expectMentions(parseError("Film \"rgb\" \"integer pixelbounds\" [10 10 0 5]\n" + W), {"hold no pixel"});
    expectMentions(parseError("Film \"rgb\" \"integer pixelbounds\" [0 10 0]\n" + W), {"takes 4 integers"});
    expectMentions(parseError("Film \"rgb\" \"float diagonal\" 0\n" + W), {"diagonal must be finite and > 0"});
}

// pbrt-v4's CIE 1931 sensor multiplies the image by its imaging ratio,
// (shutterclose − shutteropen) × iso / 100: kdar applies it to every emitter.
TEST(PbrtRealScenes, FilmIsoAndShutterScaleTheEmittersAsPbrtsSensor) {
    const std::string world = "WorldBegin\nLightSource \"point\" \"rgb I\" [2 2 2]\nLightSource \"infinite\" "
                              "\"rgb L\" [0.5 0.5 0.5]\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\nShape \"sphere\"\n";
    auto scaled = [&](const std::string& film, const std::string& camera) {
        const Scene s = parse(film + camera + world);
        EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
        EXPECT_EQ(s.lights.at(0).radiance / 2.0f, s.lights.at(1).radiance / 0.5f);
        EXPECT_EQ(s.shapes.at(0).emission / 3.0f, s.lights.at(0).radiance / 2.0f);
        return s.lights.at(0).radiance.x / 2.0f;
    };
    EXPECT_EQ(scaled("", ""), 1.0f) << "pbrt's defaults: iso 100, a shutter open from 0 to 1";
    EXPECT_EQ(scaled("Film \"rgb\" \"float iso\" 400\n", ""), 4.0f);
    EXPECT_EQ(scaled("Film \"rgb\" \"float iso\" 400\n",
                     "Camera \"perspective\" \"float shutteropen\" 0 \"float shutterclose\" 0.5\n"),
              2.0f);
    EXPECT_EQ(scaled("", "Camera \"perspective\" \"float shutteropen\" 0 \"float shutterclose\" 0.25\n"), 0.25f)
        << "a quarter of the exposure";
    EXPECT_EQ(scaled("Film \"rgb\" \"float iso\" 200\n",
                     "Camera \"perspective\" \"float shutteropen\" 0.5 \"float shutterclose\" 0.5\n"),
              2.0f)
        << "an instant (which pbrt refuses) is rendered with exposure time 1";
    // Earlier pbrt-v4's Film "scale" (scenes of the public collection give it) multiplies too.
    EXPECT_EQ(scaled("Film \"rgb\" \"float iso\" 200 \"float scale\" 1.5\n", ""), 3.0f);
    expectMentions(parseError("Film \"rgb\" \"float scale\" 0\n" + W), {"real.pbrt:1:12:", "scale must be finite and > 0"});
    expectMentions(parseError("Film \"rgb\" \"float iso\" 1e12\nWorldBegin\nLightSource \"point\" \"rgb I\" [1e30 1 1]\n"),
                   {"real.pbrt:3:", "imaging ratio", "overflows single precision"});
}

TEST(PbrtRealScenes, FilmParameterValuesAreChecked) {
    expectMentions(parseError("Film \"rgb\" \"float iso\" 0\n" + W), {"real.pbrt:1:12:", "iso must be finite and > 0"});
    expectMentions(parseError("Film \"rgb\" \"float whitebalance\" -1\n" + W), {"real.pbrt:1:12:", "whitebalance"});
    expectMentions(parseError("Film \"rgb\" \"float maxcomponentvalue\" 0\n" + W), {"maxcomponentvalue must be > 0"});
    expectMentions(parseError("Film \"rgb\" \"float cropwindow\" [0 1 0]\n" + W), {"cropwindow takes 4 numbers"});
    expectMentions(parseError("Film \"rgb\" \"float cropwindow\" [0 1.5 0 1]\n" + W), {"in [0, 1]"});
    expectMentions(parseError("Film \"rgb\" \"float cropwindow\" [0.5 0.5 0 1]\n" + W), {"x0 < x1"});
    expectMentions(parseError("Film \"rgb\" \"string sensor\" 5\n" + W), {"expected a quoted string"});
}

TEST(PbrtRealScenes, GbufferFilmRendersAsRgbWithARecord) {
    const Scene s = parse("Film \"gbuffer\" \"integer xresolution\" 32 \"integer yresolution\" 16\n"
                          "  \"string coordinatesystem\" \"world\" \"string filename\" \"g.exr\"\n" + W);
    EXPECT_EQ(s.film.width, 32);
    EXPECT_EQ(s.film.height, 16);
    EXPECT_EQ(s.film.filename, "g.exr");
    EXPECT_EQ(approximation(s, {"Film \"gbuffer\" rendered as \"rgb\""}).rfind("real.pbrt:1: ", 0), 0u);
    expectMentions(parseError("Film \"spectral\"\n" + W), {"real.pbrt:1:1:", "unsupported film type \"spectral\""});
}

// ---- named materials ----

TEST(PbrtRealScenes, NamedMaterialMayComeBeforeItsDefinition) {
    const Scene s = parse(W +
                          "NamedMaterial \"gold\"\n"
                          "Shape \"sphere\"\n"
                          "AttributeBegin\n"
                          "  NamedMaterial \"gold\"\n"
                          "  Shape \"sphere\" \"float radius\" 2\n"
                          "AttributeEnd\n"
                          "MakeNamedMaterial \"gold\" \"string type\" \"diffuse\" \"rgb reflectance\" [0.8 0.6 0.2]\n"
                          "NamedMaterial \"gold\"\n"
                          "Shape \"sphere\" \"float radius\" 3\n");
    ASSERT_EQ(s.shapes.size(), 3u);
    for (const Shape& sh : s.shapes) {
        const Material& m = s.materials.at(size_t(sh.material));
        EXPECT_EQ(m.name, "gold");
        EXPECT_EQ(m.kind, MaterialKind::Diffuse);
        EXPECT_EQ(m.reflectance, glm::vec3(0.8f, 0.6f, 0.2f));
    }
    EXPECT_EQ(s.shapes[0].material, s.shapes[2].material);  // one material, not a copy
}

TEST(PbrtRealScenes, UndefinedNamedMaterialIsStillAnErrorAtItsUse) {
    const std::string msg = parseError(W + "MakeNamedMaterial \"gold\" \"string type\" \"diffuse\"\n"
                                       "Shape \"sphere\"\nNamedMaterial \"glod\"\nShape \"sphere\"\n"
                                       "NamedMaterial \"never\"\n");
    expectMentions(msg, {"real.pbrt:5:1:", "unknown material \"glod\"", "did you mean 'gold'"});
    // Redefinition stays an error, also of a name used before its definition.
    expectMentions(parseError(W + "NamedMaterial \"a\"\nMakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n"
                              "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n"),
                   {"real.pbrt:5:1:", "\"a\" is already defined"});
}

// ---- includes ----

TEST(PbrtRealScenes, ErrorsInIncludedFilesCarryTheIncludeChain) {
    TempDir dir;
    writeFile(dir.file("inner.pbrt"), "# inner\nShape \"sphere\" \"float radius\" \"big\"\n");
    writeFile(dir.file("middle.pbrt"), "# middle\n\nInclude \"inner.pbrt\"\n");
    const std::string msg = parseError(W + "Include \"middle.pbrt\"\n", dir.file("main.pbrt"));
    const std::string expectedTail = "\n  in file included from " + dir.file("middle.pbrt") + ":3" +
                                     "\n  in file included from " + dir.file("main.pbrt") + ":3";
    EXPECT_EQ(msg.rfind(dir.file("inner.pbrt") + ":2:31: ", 0), 0u) << msg;
    ASSERT_GE(msg.size(), expectedTail.size());
    EXPECT_EQ(msg.substr(msg.size() - expectedTail.size()), expectedTail) << msg;
    // A forward NamedMaterial never defined, reported after parsing, keeps the chain of its use.
    writeFile(dir.file("uses.pbrt"), "NamedMaterial \"missing\"\n");
    const std::string late = parseError(W + "Include \"uses.pbrt\"\nShape \"sphere\"\n", dir.file("main.pbrt"));
    expectMentions(late, {dir.file("uses.pbrt") + ":1:1:", "\"missing\"",
                          "\n  in file included from " + dir.file("main.pbrt") + ":3"});
    // A PLY error inside an included file too.
    writeFile(dir.file("mesh.pbrt"), "Shape \"plymesh\" \"string filename\" \"none.ply\"\n");
    expectMentions(parseError(W + "Include \"mesh.pbrt\"\n", dir.file("main.pbrt")),
                   {"none.ply", "in file included from " + dir.file("main.pbrt") + ":3"});
}

// ---- did you mean ----

TEST(PbrtRealScenes, TyposOfDirectivesAndParametersGetASuggestion) {
    expectMentions(parseError(W + "Shpae \"sphere\"\n"), {"real.pbrt:3:1:", "unknown directive 'Shpae'",
                                                          "(did you mean 'Shape'?)"});
    expectMentions(parseError("worldbegin\n"), {"(did you mean 'WorldBegin'?)"});
    expectMentions(parseError(W + "AtributeBegin\n"), {"(did you mean 'AttributeBegin'?)"});
    expectMentions(parseError(W + "Shape \"sphere\" \"float radious\" 2\n"),
                   {"real.pbrt:3:16:", "unknown parameter \"float radious\"", "(did you mean 'radius'?)"});
    expectMentions(parseError("Camera \"perspective\" \"float fvo\" 30\n" + W), {"(did you mean 'fov'?)"});
    expectMentions(parseError("Film \"rgb\" \"integer xresolutoin\" 30\n" + W), {"(did you mean 'xresolution'?)"});
    // Nothing close: no guess.
    for (const std::string& far : {W + "Frobnicate\n", W + "Shape \"sphere\" \"float zzz\" 2\n"}) {
        const std::string msg = parseError(far);
        EXPECT_FALSE(msg.empty());
        EXPECT_EQ(msg.find("did you mean"), std::string::npos) << msg;
    }
}

// ---- lights ----

TEST(PbrtRealScenes, ASceneWithoutLightsIsRecorded) {
    const Scene dark = parse("Camera \"perspective\"\nWorldBegin\nShape \"sphere\"\n");
    EXPECT_EQ(approximation(dark, {"no lights"}).rfind("real.pbrt:2: ", 0), 0u);
    EXPECT_FALSE(anyApproximation(parse(W + "Shape \"sphere\"\n"), "no lights"));
    EXPECT_FALSE(anyApproximation(
        parse("WorldBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nShape \"sphere\"\n"), "no lights"));
}

// ---- clamped values ----

TEST(PbrtRealScenes, EveryClampedMaterialValueIsRecorded) {
    // roughness 4 → alpha 2, beyond the tracer's widest lobe (1); roughness
    // 0.001 → alpha 0.0316 and 1.5e-6 → 0.0012 are rough lobes, as in pbrt.
    const Scene s = parse(W + "Material \"conductor\" \"float roughness\" 4\nShape \"sphere\"\n");
    expectMentions(approximation(s, {"roughness alpha 2 clamped to 1"}), {"real.pbrt:3: "});
    for (const char* r : {"0.001", "1.5e-6"})
        EXPECT_FALSE(anyApproximation(parse(W + "Material \"conductor\" \"float roughness\" " + r + "\nShape \"sphere\"\n"),
                                      "clamped"))
            << r;
    // A coat of pbrt's default roughness 0 is smooth (a delta lobe in the
    // layered walk), as a conductor or dielectric of roughness 0 is a perfect
    // mirror / smooth glass; 0.05 itself is not clamped.
    for (const char* smooth : {"conductor", "dielectric", "coateddiffuse"}) {
        const Scene m = parse(W + "Material \"" + smooth + "\" \"float roughness\" 0.0000009\nShape \"sphere\"\n");
        EXPECT_FALSE(anyApproximation(m, "clamped")) << smooth;
        EXPECT_TRUE(m.materials.at(m.shapes.at(0).material).smooth) << smooth;
    }
    EXPECT_FALSE(anyApproximation(
        parse(W + "Material \"conductor\" \"float roughness\" 0.05 \"bool remaproughness\" false\nShape \"sphere\"\n"),
        "clamped"));
    EXPECT_FALSE(anyApproximation(parse(W + "Material \"conductor\" \"float roughness\" 0.01\nShape \"sphere\"\n"),
                                  "clamped"));  // alpha sqrt(0.01) = 0.1
    EXPECT_TRUE(anyApproximation(
        parse(W + "Material \"coateddiffuse\" \"float roughness\" 2 \"bool remaproughness\" false\nShape \"sphere\"\n"),
        "roughness alpha 2 clamped to 1"));
    // eta 1 and no thickness: an index-matched coat is no coat; the diffuse
    // base, exactly. With pbrt's thickness 0.01 the layer still absorbs.
    const Scene matched = parse(W + "Material \"coateddiffuse\" \"float eta\" 1 \"float roughness\" 0.1 "
                                    "\"float thickness\" 0\nShape \"sphere\"\n");
    EXPECT_FALSE(anyApproximation(matched, "eta"));
    EXPECT_EQ(matched.materials.at(matched.shapes.at(0).material).kind, MaterialKind::Diffuse);
    const Scene thick = parse(W + "Material \"coateddiffuse\" \"float eta\" 1\nShape \"sphere\"\n");
    EXPECT_EQ(thick.materials.at(thick.shapes.at(0).material).kind, MaterialKind::CoatedDiffuse);
    EXPECT_TRUE(thick.materials.at(thick.shapes.at(0).material).smooth) << "an index-matched coat passes light on";
    // Diffuse has no lobe to clamp.
    EXPECT_TRUE(parse(W + "Material \"diffuse\"\nShape \"sphere\"\n").approximations.empty());
}

// `kdar info` lists exactly the approximations `kdar render` warns about.
TEST(PbrtRealScenes, InfoListsEveryApproximationRenderDoes) {
    TempDir dir;
    writeFile(dir.file("s.pbrt"),
              "Film \"rgb\" \"integer xresolution\" 4 \"integer yresolution\" 4 \"string sensor\" \"canon_eos_5d_mkiv\"\n"
              "Sampler \"halton\" \"integer pixelsamples\" 1\nCamera \"perspective\"\nWorldBegin\n"
              "Material \"coateddiffuse\" \"float roughness\" 4\nTranslate 0 0 5\nShape \"sphere\"\n");
    const auto lines = [](const std::string& out, const std::string& prefix) {
        std::set<std::string> got;
        std::istringstream in(out);
        std::string l;
        while (std::getline(in, l))
            if (l.rfind(prefix, 0) == 0) got.insert(l.substr(prefix.size()));
        return got;
    };
    const kdar::test::CliRun info = kdar::test::runKdar("info --no-devices " + dir.file("s.pbrt"));
    ASSERT_EQ(info.exitCode, 0) << info.output;
    const kdar::test::CliRun render = kdar::test::runKdar("render " + dir.file("s.pbrt") +
                                                          " --sampler random --device cpu --tracer shared -o " +
                                                          dir.file("s.exr"));
    ASSERT_EQ(render.exitCode, 0) << render.output;
    const std::set<std::string> fromInfo = lines(info.output, "approximated: ");
    const std::set<std::string> fromRender = lines(render.output, "kdar: warning: approximated: ");
    EXPECT_EQ(fromInfo, fromRender);
    // ... and they include the ones this test is about, from load time.
    std::string all;
    for (const std::string& a : fromInfo) all += a + "\n";
    expectMentions(all, {"'sensor' \"canon_eos_5d_mkiv\" ignored", "roughness alpha 2 clamped to 1", "no lights"});
}

// `kdar info` says what the film does to the image beyond the scene's light.
TEST(PbrtRealScenes, InfoPrintsTheFilmsClampWhiteBalanceAndImagingRatio) {
    TempDir dir;
    writeFile(dir.file("f.pbrt"), "Film \"rgb\" \"float maxcomponentvalue\" 3 \"float whitebalance\" 5000 "
                                  "\"float iso\" 200 \"float scale\" 2\nCamera \"perspective\"\nWorldBegin\n" + kLight);
    const kdar::test::CliRun info = kdar::test::runKdar("info --no-devices " + dir.file("f.pbrt"));
    ASSERT_EQ(info.exitCode, 0) << info.output;
    expectMentions(info.output, {"sample clamp: largest CIE XYZ component at most 3",
                                 "white balance: from 5000 K", "imaging ratio: 4 (exposure time 1 x iso 200 / 100 x "
                                                               "film scale 2)"});
    writeFile(dir.file("plain.pbrt"), "Camera \"perspective\"\nWorldBegin\n" + kLight);
    const kdar::test::CliRun plain = kdar::test::runKdar("info --no-devices " + dir.file("plain.pbrt"));
    EXPECT_EQ(plain.output.find("sample clamp"), std::string::npos) << plain.output;
    EXPECT_EQ(plain.output.find("imaging ratio"), std::string::npos) << plain.output;
}
