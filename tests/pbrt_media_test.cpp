// pbrt_media_test.cpp — MakeNamedMedium and MediumInterface
// (host/scene/pbrt_media.cpp). kdar has no participating media: a medium only
// inside dielectric shapes is ignored and recorded (the glass renders clear:
// the same bits as the scene without the medium), every other use is an error
// naming the medium and where it was defined.
#include <gtest/gtest.h>

#include <string>

#include "kdar/error.h"
#include "render_scene_text.h"
#include "scene_error_text.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"

namespace kdar {
namespace {

const std::string kHead = "LookAt 0 0 -4  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
                          "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n"
                          "LightSource \"infinite\" \"rgb L\" [0.5 0.6 0.7]\n"
                          "Shape \"trianglemesh\" \"point3 P\" [-3 -1 2  3 -1 2  3 3 2  -3 3 2] \"integer indices\" [0 1 2 0 2 3]\n";

std::string errorOf(const std::string& text) { return test::sceneErrorOf(text, "m.pbrt"); }

TEST(PbrtMedia, AMediumInsideGlassIsIgnoredAndRecorded) {
    test::TempDir dir("kdar-media");
    const std::string glass = "Material \"dielectric\" \"float eta\" 1.5\nShape \"sphere\" \"float radius\" 0.8\n";
    const std::string medium = "MakeNamedMedium \"red-glass\" \"string type\" \"homogeneous\" \"rgb sigma_a\" [0 2 2] "
                               "\"float scale\" 3\n";
    const std::string with = kHead + medium + "AttributeBegin\nMediumInterface \"red-glass\" \"\"\n" + glass + "AttributeEnd\n";
    const Scene s = parseSceneString(with, dir.file("with.pbrt"));
    bool recorded = false;
    for (const std::string& a : s.approximations)
        recorded = recorded || (a.find("with.pbrt:11: the medium") != std::string::npos &&
                                a.find("\"red-glass\" (homogeneous, ") != std::string::npos &&
                                a.find("renders clear") != std::string::npos);
    EXPECT_TRUE(recorded) << "the ignored medium is named where it is used";
    const RenderResult a = test::renderSceneText(with, dir.file("with.pbrt"), 16, 16, 8, TracerKind::Shared, 3);
    const RenderResult b = test::renderSceneText(kHead + glass, dir.file("without.pbrt"), 16, 16, 8, TracerKind::Shared, 3);
    EXPECT_TRUE(a.image.rgb == b.image.rgb) << "the glass renders as without the medium";
    // Thin glass too, and a MediumInterface restored by AttributeEnd.
    EXPECT_EQ(errorOf(kHead + medium + "AttributeBegin\nMediumInterface \"red-glass\" \"\"\nMaterial \"thindielectric\"\n"
                                       "Shape \"sphere\"\nAttributeEnd\nMaterial \"diffuse\"\nShape \"sphere\"\n"),
              "(no error)");
}

TEST(PbrtMedia, EveryOtherUseOfAMediumIsAnErrorNamingIt) {
    const std::string fog = "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n";
    auto expectIn = [](const std::string& msg, std::initializer_list<const char*> parts) {
        for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    };
    // Outside a shape (one name is both sides, as in pbrt-v4).
    expectIn(errorOf(kHead + fog + "MediumInterface \"fog\"\nMaterial \"dielectric\"\nShape \"sphere\"\n"),
             {"m.pbrt:10:1:", "kdar has no participating media", "\"fog\" (homogeneous, m.pbrt:7:1)", "outside this shape"});
    // Inside a shape that is not a dielectric (pbrt's "interface" boundaries; a diffuse one here).
    expectIn(errorOf(kHead + fog + "MediumInterface \"fog\" \"\"\nMaterial \"diffuse\"\nShape \"sphere\"\n"),
             {"m.pbrt:10:1:", "inside a shape that is not a dielectric"});
    // Around the camera (the outside medium at Camera) or a light.
    expectIn(errorOf(fog + "MediumInterface \"\" \"fog\"\nCamera \"perspective\"\nWorldBegin\n"),
             {"m.pbrt:3:1:", "the camera's"});
    expectIn(errorOf("WorldBegin\n" + fog + "MediumInterface \"fog\"\nLightSource \"point\"\n"),
             {"m.pbrt:4:1:", "a light's"});
    expectIn(errorOf(kHead + "MediumInterface \"fgo\" \"\"\nMaterial \"dielectric\"\nShape \"sphere\"\n" + fog),
             {"m.pbrt:9:1:", "no medium named \"fgo\"", "did you mean 'fog'"});
    expectIn(errorOf("MakeNamedMedium \"m\" \"string type\" \"homogenous\"\n"),
             {"m.pbrt:1:", "unknown medium type \"homogenous\"", "did you mean 'homogeneous'"});
    expectIn(errorOf("MakeNamedMedium \"m\"\n"), {"m.pbrt:1:1:", "needs a \"string type\""});
    expectIn(errorOf(fog + fog), {"m.pbrt:2:1:", "\"fog\" is already defined, at m.pbrt:1:1"});
}

}  // namespace
}  // namespace kdar
