// pbrt_motion_test.cpp — decompose(), interpolate() and the motion directives
// (ActiveTransform, TransformTimes, camera motion) against hand-computed poses.
#include <gtest/gtest.h>

#include <cmath>

#include "kdar/error.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "scene/transform.h"

using namespace kdar;

namespace {

Scene parse(const std::string& text) { return parseSceneString(text, "motion.pbrt"); }

glm::vec3 apply(const glm::mat4& m, glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); }

void expectNear(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps) << "x";
    EXPECT_NEAR(a.y, b.y, eps) << "y";
    EXPECT_NEAR(a.z, b.z, eps) << "z";
}

const float kHalf = std::sqrt(0.5f);

}  // namespace

TEST(PbrtMotion, DecomposeSplitsTranslationRotationScale) {
    glm::mat4 m = pbrtTranslate({1, 2, 3}) * pbrtRotate(90, {0, 0, 1}) * pbrtScale({2, 3, 4});
    DecomposedTransform d = decompose(m);
    expectNear(d.translation, {1, 2, 3});
    // 90° about z: q = (cos 45°, 0, 0, sin 45°).
    EXPECT_NEAR(std::fabs(d.rotation.w), kHalf, 1e-5f);
    EXPECT_NEAR(std::fabs(d.rotation.z), kHalf, 1e-5f);
    EXPECT_NEAR(d.rotation.x, 0.0f, 1e-5f);
    EXPECT_NEAR(d.rotation.y, 0.0f, 1e-5f);
    EXPECT_NEAR(d.scale[0][0], 2.0f, 1e-4f);
    EXPECT_NEAR(d.scale[1][1], 3.0f, 1e-4f);
    EXPECT_NEAR(d.scale[2][2], 4.0f, 1e-4f);
    EXPECT_NEAR(d.scale[1][0], 0.0f, 1e-4f);
    glm::mat4 back = compose(d);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(back[c][r], m[c][r], 1e-4f);
}

TEST(PbrtMotion, DecomposeKeepsMirrorsInTheScale) {
    glm::mat4 m = pbrtTranslate({0, 1, 0}) * pbrtRotate(30, {1, 1, 0}) * pbrtScale({-1, 1, 1});
    DecomposedTransform d = decompose(m);
    glm::mat3 R = glm::mat3_cast(d.rotation);
    EXPECT_NEAR(glm::determinant(R), 1.0f, 1e-5f);  // a proper rotation
    glm::mat4 back = compose(d);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(back[c][r], m[c][r], 1e-4f);
}

TEST(PbrtMotion, TranslationInterpolatesLinearlyAndClamps) {
    AnimatedTransform at;
    at.start = pbrtTranslate({0, 0, 0});
    at.end = pbrtTranslate({2, -4, 0});
    expectNear(apply(interpolate(at, 0.0f), {0, 0, 0}), {0, 0, 0});
    expectNear(apply(interpolate(at, 0.5f), {0, 0, 0}), {1, -2, 0});
    expectNear(apply(interpolate(at, 0.25f), {0, 0, 0}), {0.5f, -1, 0});
    expectNear(apply(interpolate(at, 1.0f), {0, 0, 0}), {2, -4, 0});
    expectNear(apply(interpolate(at, -3.0f), {0, 0, 0}), {0, 0, 0});
    expectNear(apply(interpolate(at, 7.0f), {0, 0, 0}), {2, -4, 0});
}

TEST(PbrtMotion, ActiveTransformGivesTwoTransformSets) {
    Scene s = parse(R"(WorldBegin
Translate 0 1 0
ActiveTransform StartTime
Translate 0 0 0
ActiveTransform EndTime
Translate 2 0 0
ActiveTransform All
Shape "sphere"
)");
    ASSERT_EQ(s.shapes.size(), 1u);
    const AnimatedTransform& at = s.shapes[0].objectToWorld;
    EXPECT_TRUE(at.animated());
    EXPECT_FLOAT_EQ(at.startTime, 0.0f);
    EXPECT_FLOAT_EQ(at.endTime, 1.0f);
    expectNear(apply(interpolate(at, 0.0f), {0, 0, 0}), {0, 1, 0});
    expectNear(apply(interpolate(at, 0.5f), {0, 0, 0}), {1, 1, 0});
    expectNear(apply(interpolate(at, 1.0f), {0, 0, 0}), {2, 1, 0});
    EXPECT_EQ(deriveRenderSpace(s).D(), 3);
}

TEST(PbrtMotion, QuarterTurnIsHalfwayAtFortyFiveDegrees) {
    Scene s = parse("WorldBegin\nActiveTransform EndTime\nRotate 90 0 0 1\nActiveTransform All\nShape \"sphere\"\n");
    const AnimatedTransform& at = s.shapes[0].objectToWorld;
    expectNear(apply(interpolate(at, 0.0f), {1, 0, 0}), {1, 0, 0});
    expectNear(apply(interpolate(at, 0.5f), {1, 0, 0}), {kHalf, kHalf, 0});
    expectNear(apply(interpolate(at, 1.0f), {1, 0, 0}), {0, 1, 0});
}

TEST(PbrtMotion, RotationTakesTheShortestArc) {
    // 270° about z is -90° the short way: halfway is -45°, not +135°.
    Scene s = parse("WorldBegin\nActiveTransform EndTime\nRotate 270 0 0 1\nActiveTransform All\nShape \"sphere\"\n");
    const AnimatedTransform& at = s.shapes[0].objectToWorld;
    expectNear(apply(interpolate(at, 0.5f), {1, 0, 0}), {kHalf, -kHalf, 0});
    expectNear(apply(interpolate(at, 1.0f), {1, 0, 0}), {0, -1, 0});
}

TEST(PbrtMotion, ScaleInterpolatesLinearly) {
    AnimatedTransform at;
    at.end = pbrtScale({3, 3, 3});
    expectNear(apply(interpolate(at, 0.5f), {1, 1, 1}), {2, 2, 2}, 1e-4f);
}

TEST(PbrtMotion, TransformTimesSetTheInterval) {
    Scene s = parse(R"(TransformTimes 0.2 0.8
WorldBegin
ActiveTransform EndTime
Translate 0 0 6
ActiveTransform All
Shape "sphere"
)");
    const AnimatedTransform& at = s.shapes[0].objectToWorld;
    EXPECT_FLOAT_EQ(at.startTime, 0.2f);
    EXPECT_FLOAT_EQ(at.endTime, 0.8f);
    expectNear(apply(interpolate(at, 0.0f), {0, 0, 0}), {0, 0, 0});
    expectNear(apply(interpolate(at, 0.5f), {0, 0, 0}), {0, 0, 3});
    expectNear(apply(interpolate(at, 0.35f), {0, 0, 0}), {0, 0, 1.5f});
    expectNear(apply(interpolate(at, 1.0f), {0, 0, 0}), {0, 0, 6});
}

TEST(PbrtMotion, CameraMotionComesFromBothTransformSets) {
    // The CTM at Camera is camera-from-world: moving the world by -x at the end
    // moves the camera by +x.
    Scene s = parse(R"(ActiveTransform EndTime
Translate -1 0 0
ActiveTransform All
Camera "perspective"
WorldBegin
Shape "sphere"
)");
    const AnimatedTransform& c = s.camera.cameraToWorld;
    EXPECT_TRUE(c.animated());
    expectNear(apply(interpolate(c, 0.0f), {0, 0, 0}), {0, 0, 0});
    expectNear(apply(interpolate(c, 0.5f), {0, 0, 0}), {0.5f, 0, 0});
    expectNear(apply(interpolate(c, 1.0f), {0, 0, 0}), {1, 0, 0});
    EXPECT_EQ(deriveRenderSpace(s).D(), 3);
}

TEST(PbrtMotion, AttributeScopesRestoreTheActiveSet) {
    Scene s = parse(R"(WorldBegin
AttributeBegin
  ActiveTransform EndTime
AttributeEnd
Translate 1 0 0
Shape "sphere"
)");
    EXPECT_FALSE(s.shapes[0].objectToWorld.animated());
    expectNear(apply(s.shapes[0].objectToWorld.start, {0, 0, 0}), {1, 0, 0});
}
