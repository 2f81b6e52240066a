// pbrt_real_scenes_test.cpp — what real pbrt-v4 scenes use and kdar's parser
// now accepts: Film "rgb" sensor/crop parameters and Film "gbuffer".
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "kdar/error.h"
#include "scene/pbrt_parser.h"

using namespace kdar;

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
