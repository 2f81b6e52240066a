// render_space_test.cpp — D and the dimension list follow from the scene alone.
#include <gtest/gtest.h>

#include "scene/derive_space.h"

using namespace kdar;

namespace {

Scene staticScene() {
    Scene s;
    s.materials.push_back(Material{});
    Shape sphere;
    sphere.kind = ShapeKind::Sphere;
    sphere.where = "test.pbrt:3";
    s.shapes.push_back(sphere);
    return s;
}

std::string names(const RenderSpace& r) {
    std::string out;
    for (Dim d : r.dims) out += std::string(dimName(d)) + " ";
    return out;
}

}  // namespace

TEST(RenderSpace, StaticPinholeSceneIsTwoDimensional) {
    RenderSpace r = deriveRenderSpace(staticScene());
    EXPECT_EQ(r.D(), 2);
    EXPECT_EQ(names(r), "x y ");
}

TEST(RenderSpace, EachFeatureAddsItsDimensions) {
    Scene s = staticScene();
    s.shapes[0].objectToWorld.end[3][0] = 1.0f;  // translate during [0,1]
    EXPECT_EQ(names(deriveRenderSpace(s)), "x y t ");
    s.camera.lensRadius = 0.1f;
    EXPECT_EQ(names(deriveRenderSpace(s)), "x y t u v ");
    Shape light = s.shapes[0];
    light.emission = glm::vec3(1.0f);
    light.objectToWorld = AnimatedTransform{};
    s.shapes.push_back(light);
    RenderSpace r = deriveRenderSpace(s);
    EXPECT_EQ(names(r), "x y t u v ls lt ");
    EXPECT_EQ(r.D(), 7);
    EXPECT_NE(r.reasons[2].find("test.pbrt:3"), std::string::npos) << r.reasons[2];
}

TEST(RenderSpace, MotionOutsideTheShutterAddsNoTime) {
    Scene s = staticScene();
    s.shapes[0].objectToWorld.end[3][0] = 1.0f;
    s.shapes[0].objectToWorld.startTime = 2.0f;
    s.shapes[0].objectToWorld.endTime = 3.0f;
    s.camera.shutterOpen = 0.0f;
    s.camera.shutterClose = 1.0f;
    EXPECT_EQ(deriveRenderSpace(s).D(), 2);
    s.camera.shutterClose = 0.0f;  // closed shutter: nothing can move
    s.shapes[0].objectToWorld.startTime = 0.0f;
    EXPECT_EQ(deriveRenderSpace(s).D(), 2);
}

TEST(RenderSpace, LensOnlyGivesFourDimensions) {
    Scene s = staticScene();
    s.camera.lensRadius = 0.05f;
    RenderSpace r = deriveRenderSpace(s);
    EXPECT_EQ(names(r), "x y u v ");
    EXPECT_EQ(r.indexOf(Dim::LensV), 3);
    EXPECT_EQ(r.indexOf(Dim::Time), -1);
}
