// pbrt_real_scenes_test.cpp — what real pbrt-v4 scenes use and kdar's parser
// now accepts or words better: Film "rgb" sensor/crop parameters, Film
// "gbuffer", NamedMaterial before MakeNamedMaterial, the include chain in
// errors and "did you mean" for typos.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <vector>

#include "kdar/error.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::TempDir;

namespace {

const std::string kLight = "LightSource \"point\" \"rgb I\" [1 1 1]\n";
const std::string W = "WorldBegin\n" + kLight;  // lines 1-2 of a world block with a light

Scene parse(const std::string& text, const LoadOptions& o = {}) { return parseSceneString(text, "real.pbrt", o); }

std::string parseError(const std::string& text, const std::string& path = "real.pbrt", const LoadOptions& o = {}) {
    try {
        parseSceneString(text, path, o);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

void expectMentions(const std::string& msg, const std::vector<std::string>& needles) {
    EXPECT_FALSE(msg.empty()) << "no error";
    for (const std::string& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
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
                          "  \"float iso\" 400\n"
                          "  \"float whitebalance\" 5000\n"
                          "  \"string sensor\" \"canon_eos_5d_mkiv\"\n"
                          "  \"float maxcomponentvalue\" 10\n"
                          "  \"float cropwindow\" [0.25 0.75 0 0.5]\n" + W);
    EXPECT_EQ(approximation(s, {"'iso' 400 ignored"}).rfind("real.pbrt:2: ", 0), 0u);
    EXPECT_EQ(approximation(s, {"'whitebalance' 5000 ignored"}).rfind("real.pbrt:3: ", 0), 0u);
    EXPECT_EQ(approximation(s, {"'sensor' \"canon_eos_5d_mkiv\" ignored"}).rfind("real.pbrt:4: ", 0), 0u);
    EXPECT_EQ(approximation(s, {"'maxcomponentvalue' 10 ignored"}).rfind("real.pbrt:5: ", 0), 0u);
    // pbrt's crop of 200x100 by [0.25 0.75 0 0.5]: x 50..150, y 0..50 → 100x50.
    const std::string crop = approximation(s, {"'cropwindow' [0.25 0.75 0 0.5] ignored"});
    EXPECT_EQ(crop.rfind("real.pbrt:6: ", 0), 0u) << crop;
    expectMentions(crop, {"whole 200x100 image", "100x50 crop"});
    EXPECT_EQ(s.approximations.size(), 5u);
    // With strict loading, the first is an error at its parameter.
    expectMentions(parseError("Film \"rgb\" \"float iso\" 400\n" + W, "real.pbrt", LoadOptions{true}),
                   {"real.pbrt:1:12:", "iso", "strict"});
}

TEST(PbrtRealScenes, FilmParameterValuesAreChecked) {
    expectMentions(parseError("Film \"rgb\" \"float iso\" 0\n" + W), {"real.pbrt:1:12:", "iso must be > 0"});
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
