// pbrt_instancing_test.cpp — pbrt-v4's object instancing (ObjectBegin /
// ObjectEnd / ObjectInstance), which kdar flattens into copies
// (pbrt_parser.cpp objectInstance): each instance is placed by its CTM times
// the CTM of its shapes' definition; the image equals, bit for bit, that of
// the same shapes written out with those transforms; the definition alone
// renders nothing; misuse is an error at the directive.
#include <gtest/gtest.h>

#include <string>

#include "kdar/error.h"
#include "kdar/sampler.h"
#include "render_scene_text.h"
#include "scene_error_text.h"
#include "scene/pbrt_parser.h"

namespace kdar {
namespace {

const std::string kHead = "LookAt 0 0 -6  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 60\n"
                          "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24\nWorldBegin\n"
                          "LightSource \"distant\" \"point3 from\" [0.3 0.5 -1] \"point3 to\" [0 0 0] \"rgb L\" [2 2 2]\n";
const std::string kQuad = "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  1 1 0  0 1 0] "
                          "\"integer indices\" [0 2 1 0 3 2]\n";

glm::vec3 worldOfVertex(const Shape& s, int v, bool end = false) {
    return glm::vec3((end ? s.objectToWorld.end : s.objectToWorld.start) * glm::vec4(s.mesh.positions[size_t(v)], 1.0f));
}

std::string errorOf(const std::string& text) { return test::sceneErrorOf(text, "inst.pbrt"); }

TEST(PbrtInstancing, AnInstanceIsItsCtmTimesTheDefinitionsCtm) {
    const Scene s = parseSceneString(kHead + "ObjectBegin \"q\"\nTranslate 1 0 0\n" + kQuad + "ObjectEnd\n"
                                     "AttributeBegin\nTranslate 0 2 0\nObjectInstance \"q\"\nAttributeEnd\n"
                                     "AttributeBegin\nRotate 90 0 0 1\nObjectInstance \"q\"\nAttributeEnd\n"
                                     "AttributeBegin\nActiveTransform EndTime\nTranslate 0 0 3\nActiveTransform All\n"
                                     "ObjectInstance \"q\"\nAttributeEnd\n",
                                     "inst.pbrt");
    ASSERT_EQ(s.shapes.size(), 3u) << "three instances; the definition itself is not in the scene";
    // Vertex (0, 0, 0), defined at x = 1: (1, 2, 0); turned 90° about z: (0, 1, 0).
    const glm::vec3 a = worldOfVertex(s.shapes[0], 0), b = worldOfVertex(s.shapes[1], 0);
    EXPECT_NEAR(a.x, 1.0f, 1e-6f);
    EXPECT_NEAR(a.y, 2.0f, 1e-6f);
    EXPECT_NEAR(b.x, 0.0f, 1e-6f);
    EXPECT_NEAR(b.y, 1.0f, 1e-6f);
    // Vertex (1, 1, 0) of the moving instance: (2, 1, 0) at the start, (2, 1, 3) at the end.
    EXPECT_EQ(worldOfVertex(s.shapes[2], 2), glm::vec3(2.0f, 1.0f, 0.0f));
    EXPECT_EQ(worldOfVertex(s.shapes[2], 2, true), glm::vec3(2.0f, 1.0f, 3.0f));
    // pbrt-v4 resolves instances after the scene: one used before its ObjectBegin is placed too.
    const Scene early = parseSceneString(kHead + "Translate 0 2 0\nObjectInstance \"q\"\nIdentity\n"
                                         "ObjectBegin \"q\"\nTranslate 1 0 0\n" + kQuad + "ObjectEnd\n", "inst.pbrt");
    ASSERT_EQ(early.shapes.size(), 1u);
    EXPECT_EQ(worldOfVertex(early.shapes[0], 0), a);
    // A definition never instanced renders nothing.
    EXPECT_TRUE(parseSceneString(kHead + "ObjectBegin \"q\"\n" + kQuad + "ObjectEnd\n", "inst.pbrt").shapes.empty());
}

// A rotating instance moves its shapes along the arc, as pbrt-v4 interpolates
// the instance's transform alone and applies the definition's after it: at
// time ½ of a 90° turn about y, the vertex defined at x = 2 is at 45°.
TEST(PbrtInstancing, AMovingInstanceInterpolatesItsOwnTransformOnly) {
    const Scene s = parseSceneString(kHead + "ObjectBegin \"q\"\nTranslate 2 0 0\n" + kQuad + "ObjectEnd\n"
                                     "ActiveTransform EndTime\nRotate 90 0 1 0\nActiveTransform All\n"
                                     "ObjectInstance \"q\"\n", "inst.pbrt");
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_TRUE(s.approximations.empty()) << s.approximations.front();
    const Shape& q = s.shapes[0];
    // The instance's own motion, from the identity to the 90° turn, over the
    // definition's translation now in the vertices.
    EXPECT_EQ(q.objectToWorld.start, glm::mat4(1.0f));
    EXPECT_NEAR(q.mesh.positions[0].x, 2.0f, 1e-6f);
    // A quadric cannot carry it: the product is interpolated, and recorded.
    const Scene quad = parseSceneString(kHead + "ObjectBegin \"b\"\nTranslate 2 0 0\nShape \"sphere\"\nObjectEnd\n"
                                        "ActiveTransform EndTime\nRotate 90 0 1 0\nActiveTransform All\n"
                                        "ObjectInstance \"b\"\n", "inst.pbrt");
    bool recorded = false;
    for (const std::string& a : quad.approximations) recorded = recorded || a.find("chord, not the arc") != std::string::npos;
    EXPECT_TRUE(recorded);
}

TEST(PbrtInstancing, AnInstancedSceneRendersTheBitsOfItsShapesWrittenOut) {
    const std::string material = "Material \"diffuse\" \"rgb reflectance\" [0.7 0.5 0.3]\n";
    const std::string instanced = kHead + "ObjectBegin \"pair\"\n" + material + "Translate -1 -1 0\n" + kQuad +
                                  "Translate 0 0 0.5\nShape \"sphere\" \"float radius\" 0.4\nObjectEnd\n"
                                  "AttributeBegin\nTranslate -1 0 1\nObjectInstance \"pair\"\nAttributeEnd\n"
                                  "AttributeBegin\nTranslate 1.2 0.3 0\nScale 0.5 0.5 0.5\nObjectInstance \"pair\"\n"
                                  "AttributeEnd\n";
    const std::string written = kHead + "AttributeBegin\n" + material + "Translate -1 0 1\nTranslate -1 -1 0\n" +
                                kQuad + "Translate 0 0 0.5\nShape \"sphere\" \"float radius\" 0.4\nAttributeEnd\n" +
                                "AttributeBegin\n" + material + "Translate 1.2 0.3 0\nScale 0.5 0.5 0.5\n"
                                "Translate -1 -1 0\n" + kQuad +
                                "Translate 0 0 0.5\nShape \"sphere\" \"float radius\" 0.4\nAttributeEnd\n";
    for (TracerKind tracer : {TracerKind::Shared, TracerKind::Embree}) {
        const RenderResult a = test::renderSceneText(instanced, "inst.pbrt", 24, 24, 4, tracer, 3);
        const RenderResult b = test::renderSceneText(written, "flat.pbrt", 24, 24, 4, tracer, 3);
        EXPECT_EQ(a.image.rgb, b.image.rgb);
        double lit = 0.0;
        for (float v : a.image.rgb) lit += v;
        EXPECT_GT(lit, 1.0) << "the instances are seen";
    }
}

TEST(PbrtInstancing, MisuseIsAnErrorAtTheDirective) {
    const std::string def = "ObjectBegin \"tree\"\n" + kQuad + "ObjectEnd\n";
    auto expectError = [](const std::string& e, const std::string& where, const std::string& what) {
        EXPECT_NE(e.find(where), std::string::npos) << e;
        EXPECT_NE(e.find(what), std::string::npos) << e;
    };
    expectError(errorOf(kHead + def + "ObjectInstance \"tre\"\n"), "inst.pbrt:9:",
                "no ObjectBegin in the scene defines it (did you mean 'tree'?)");
    expectError(errorOf(kHead + "ObjectBegin \"a\"\nObjectBegin \"b\"\n"), "inst.pbrt:7:", "does not nest");
    expectError(errorOf(kHead + def + "ObjectBegin \"x\"\nObjectInstance \"tree\"\n"), "inst.pbrt:10:",
                "inside the definition of \"x\"");
    expectError(errorOf(kHead + "ObjectBegin \"a\"\nAttributeEnd\n"), "inst.pbrt:7:", "would close the ObjectBegin");
    expectError(errorOf(kHead + "ObjectBegin \"a\"\n" + kQuad), "inst.pbrt:6:", "missing ObjectEnd");
    expectError(errorOf(kHead + def + def), "inst.pbrt:9:", "already defined at inst.pbrt:6");
    expectError(errorOf(kHead + "ObjectEnd\n"), "inst.pbrt:6:", "ObjectEnd without a matching ObjectBegin");
    expectError(errorOf(kHead + "ObjectBegin \"a\"\nAttributeBegin\nObjectEnd\n"), "inst.pbrt:8:",
                "before the AttributeBegin at inst.pbrt:7");
    expectError(errorOf("ObjectBegin \"a\"\n"), "inst.pbrt:1:", "WorldBegin");
    // The copies are bounded: a million and one instances of a sphere are refused.
    {
        std::string many = kHead + "ObjectBegin \"s\"\nShape \"sphere\"\nObjectEnd\n";
        for (int i = 0; i < 1000001; ++i) many += "ObjectInstance \"s\"\n";
        expectError(errorOf(many), "inst.pbrt:1000009:", "copy 1000001 shapes, more than the 1000000");
    }
    // An area light inside a definition emits nothing, as in pbrt-v4 (recorded).
    const Scene s = parseSceneString(kHead + "ObjectBegin \"lamp\"\nAreaLightSource \"diffuse\" \"rgb L\" [5 5 5]\n" +
                                     kQuad + "ObjectEnd\nObjectInstance \"lamp\"\n", "inst.pbrt");
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_FALSE(s.shapes[0].isAreaLight());
    bool recorded = false;
    for (const std::string& a : s.approximations) recorded = recorded || a.find("emits nothing") != std::string::npos;
    EXPECT_TRUE(recorded);
}

}  // namespace
}  // namespace kdar
