// scene_float_range_test.cpp — numbers finite as double but not as float
// (issue 12): transform arguments, parameters and products that overflow
// single precision are parse errors naming file:line:column and the value,
// instead of turning into inf/NaN transforms (the shape vanished and NaN
// counted as motion).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "kdar/error.h"
#include "scene/pbrt_parser.h"

using namespace kdar;

namespace {

void expectError(const std::string& text, const std::vector<std::string>& needles) {
    try {
        parseSceneString(text, "bad.pbrt");
        ADD_FAILURE() << "no error for:\n" << text;
    } catch (const Error& e) {
        std::string msg = e.what();
        for (const std::string& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
    }
}

const std::string W = "WorldBegin\n";  // line 1; the line under test is line 2
const std::string kShape = "Shape \"sphere\"\n";

// The image of `v` under the 3×3 part of the only shape's transform.
glm::vec3 mapped(const std::string& directive, const glm::vec3& v) {
    Scene s = parseSceneString(W + directive + "\n" + kShape, "ok.pbrt");
    return glm::vec3(s.shapes.at(0).objectToWorld.start * glm::vec4(v, 0.0f));
}

}  // namespace

TEST(SceneFloatRange, TransformArgumentsBeyondFloatAreRefusedAtTheValue) {
    expectError(W + "Translate 1e39 0 0\n" + kShape, {"bad.pbrt:2:11:", "Translate", "'1e39'", "single precision"});
    expectError(W + "Rotate 30 0 1 1e308\n" + kShape, {"bad.pbrt:2:15:", "Rotate", "'1e308'"});
    expectError(W + "Scale 1 -3.5e38 1\n" + kShape, {"bad.pbrt:2:9:", "'-3.5e38'"});
    expectError("TransformTimes 0 1e39\n" + W, {"bad.pbrt:1:18:", "TransformTimes", "'1e39'"});
    expectError(W + "ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 4e38 0 0 1]\n" + kShape, {"bad.pbrt:2:42:", "'4e38'"});
}

TEST(SceneFloatRange, ParameterValuesBeyondFloatAreRefusedAtTheValue) {
    expectError(W + "Shape \"sphere\" \"float radius\" [ 1e39 ]\n", {"bad.pbrt:2:33:", "\"float radius\"", "'1e39'"});
    // A wavelength of 1e39 nm used to pass: the spectrum just ended there.
    expectError(W + "Material \"diffuse\" \"spectrum reflectance\" [300 0.5 1e39 0.5]\n",
                {"bad.pbrt:2:52:", "\"spectrum reflectance\"", "'1e39'"});
    // The largest float itself is a finite number (a radius of 3.4e38 is too,
    // but beyond the 1e18 of world coordinates: docs/limits.md).
    EXPECT_NO_THROW(parseSceneString(W + "LightSource \"point\" \"float scale\" 3.4e38\n", "ok.pbrt"));
}

TEST(SceneFloatRange, ATransformWhoseProductOverflowsIsRefusedAtTheDirective) {
    expectError(W + "Scale 1e30 1e30 1e30\nScale 1e30 1 1\n" + kShape, {"bad.pbrt:3:1:", "Scale", "non-finite"});
    expectError(W + "Translate 3e38 0 0\nTranslate 3e38 0 0\n" + kShape, {"bad.pbrt:3:1:", "Translate", "non-finite"});
    expectError(W + "Transform [1e20 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]\nConcatTransform [1e20 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]\n" +
                    kShape,
                {"bad.pbrt:3:1:", "ConcatTransform", "non-finite"});
    // Only the active transform set is checked and changed: the end-time one overflows here.
    expectError(W + "Scale 1e30 1 1\nActiveTransform EndTime\nScale 1e30 1 1\n" + kShape, {"bad.pbrt:4:1:", "Scale"});
}

TEST(SceneFloatRange, RotateNormalisesExtremeButFiniteAxes) {
    // (0, 1, 1e20) is the z axis to float precision; its squared length
    // overflows float. (1e-30, 0, 0) is the x axis; its squared length underflows.
    glm::vec3 x = mapped("Rotate 90 0 1 1e20", {1, 0, 0});
    EXPECT_NEAR(x.x, 0.0f, 1e-6f);
    EXPECT_NEAR(x.y, 1.0f, 1e-6f);
    EXPECT_NEAR(x.z, 0.0f, 1e-6f);
    glm::vec3 y = mapped("Rotate 90 1e-30 0 0", {0, 1, 0});
    EXPECT_NEAR(y.x, 0.0f, 1e-6f);
    EXPECT_NEAR(y.y, 0.0f, 1e-6f);
    EXPECT_NEAR(y.z, 1.0f, 1e-6f);
}

// Every shape is an instance entered through its inverse transform: a
// singular one (or one whose float inverse overflows) made rays of inf/NaN
// and Embree aborted the process. Refused at the Shape, naming the reason.
TEST(SceneFloatRange, ShapesPlacedBySingularTransformsAreRefused) {
    expectError(W + "Scale 0 1 1\n" + kShape, {"bad.pbrt:3:1:", "Shape \"sphere\"", "singular"});
    expectError(W + "Scale 1e-20 1e-20 1e-20\n" + kShape, {"bad.pbrt:3:1:", "singular", "overflows single precision"});
    expectError(W + "Transform [1 0 0 0  2 0 0 0  0 0 1 0  0 0 0 1]\n" + kShape, {"bad.pbrt:3:1:", "singular"});
    // Only at the end time:
    expectError(W + "ActiveTransform EndTime\nScale 1 1 0\nActiveTransform All\n" + kShape,
                {"bad.pbrt:5:1:", "singular", "end time"});
    // Invertible at both ends, singular half way: a mirror flip over the shutter.
    expectError(W + "ActiveTransform EndTime\nScale -1 1 1\nActiveTransform All\n" + kShape,
                {"bad.pbrt:5:1:", "motion passes through a singular transform"});
    // A static mirror, a tiny but invertible scale and a rotating motion are fine.
    EXPECT_NO_THROW(parseSceneString(W + "Scale -1 1 1\n" + kShape, "ok.pbrt"));
    EXPECT_NO_THROW(parseSceneString(W + "Scale 1e-6 1e-6 1e-6\n" + kShape, "ok.pbrt"));
    EXPECT_NO_THROW(
        parseSceneString(W + "ActiveTransform EndTime\nRotate 170 0 1 0\nActiveTransform All\n" + kShape, "ok.pbrt"));
}

TEST(SceneFloatRange, LensRadiusBeyondEmbreesRangeIsRefused) {
    expectError("Camera \"perspective\" \"float lensradius\" 1e19\n" + W, {"bad.pbrt:1:", "lensradius", "1e18"});
    EXPECT_NO_THROW(parseSceneString("Camera \"perspective\" \"float lensradius\" 1e18\n" + W, "ok.pbrt"));
}

TEST(SceneFloatRange, EmissionThatOverflowsFloatIsRefusedAtTheScale) {
    expectError(W + "LightSource \"point\" \"rgb I\" [1e30 1 1] \"float scale\" 1e10\n",
                {"bad.pbrt:2:40:", "I times scale overflows single precision"});
    expectError(W + "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1e30] \"float scale\" 1e9\n" + kShape,
                {"bad.pbrt:2:", "L times scale overflows"});
    expectError(W + "LightSource \"infinite\" \"rgb L\" [3e38 1 1] \"float scale\" 2\n", {"bad.pbrt:2:", "overflows"});
    expectError(W + "LightSource \"distant\" \"rgb L\" [3e38 1 1] \"float scale\" 2\n", {"bad.pbrt:2:", "overflows"});
    Scene s = parseSceneString(W + "LightSource \"point\" \"rgb I\" [1e30 1 1] \"float scale\" 1e8\n", "ok.pbrt");
    EXPECT_FLOAT_EQ(s.lights.at(0).radiance.x, 1e38f);
}
