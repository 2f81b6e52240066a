// pbrt_scenes_test.cpp — the bundled scenes (scenes/*.pbrt) load, stay small, and
// switch on exactly the render-space dimensions they were built to show.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"

using namespace kdar;

namespace {

struct Expect {
    const char* file;
    const char* dims;
};

std::string dimList(const RenderSpace& r) {
    std::string out;
    for (Dim d : r.dims) out += std::string(out.empty() ? "" : " ") + dimName(d);
    return out;
}

Scene load(const std::string& file) { return loadScene(std::string(KDAR_SOURCE_DIR) + "/scenes/" + file); }

}  // namespace

TEST(SceneFiles, BundledScenesHaveTheirDimensions) {
    const Expect all[] = {
        {"default.pbrt", "x y t u v ls lt"}, {"motion_balls.pbrt", "x y t"},   {"pool_dof.pbrt", "x y u v ls lt"},
        {"soft_shadows.pbrt", "x y ls lt"},  {"pinhole_static.pbrt", "x y"},
    };
    for (const Expect& e : all) {
        SCOPED_TRACE(e.file);
        Scene s = load(e.file);
        EXPECT_EQ(dimList(deriveRenderSpace(s)), e.dims);
        EXPECT_LT(s.triangleCount(), 5000u);
        EXPECT_GT(s.shapes.size(), 0u);
        EXPECT_LE(size_t(s.film.width) * size_t(s.film.height), size_t(320 * 240));
    }
}

TEST(SceneFiles, DefaultSceneShowsAllThreeEffects) {
    Scene s = load("default.pbrt");
    EXPECT_EQ(s.film.width, 320);
    EXPECT_EQ(s.film.height, 240);
    EXPECT_EQ(s.samplesPerPixel, 16);
    EXPECT_GT(s.camera.lensRadius, 0.0f);
    // Focused on an object, with objects well in front of and behind the focal plane.
    glm::mat4 w2c = glm::inverse(s.camera.cameraToWorld.start);
    float f = s.camera.focalDistance, nearest = 1e30f, farthest = -1e30f;
    bool focusedOnOne = false;
    for (const Shape& sh : s.shapes) {
        float z = (w2c * interpolate(sh.objectToWorld, 0.0f) * glm::vec4(0, 0, 0, 1)).z;  // camera depth
        if (sh.kind == ShapeKind::Sphere && std::fabs(z - f) < 0.1f * sh.radius) focusedOnOne = true;
        if (sh.isAreaLight() || sh.mesh.triangles.size() == 2) continue;  // light and floor
        nearest = std::min(nearest, z);
        farthest = std::max(farthest, z);
    }
    EXPECT_TRUE(focusedOnOne) << "focal distance " << f;
    EXPECT_LT(nearest, f - 1.0f);
    EXPECT_GT(farthest, f + 1.0f);
    bool diffuse = false, coated = false, conductor = false;
    for (const Shape& sh : s.shapes) {
        MaterialKind k = s.materials[sh.material].kind;
        diffuse |= k == MaterialKind::Diffuse;
        coated |= k == MaterialKind::CoatedDiffuse;
        conductor |= k == MaterialKind::Conductor;
    }
    EXPECT_TRUE(diffuse);
    EXPECT_TRUE(coated);
    EXPECT_TRUE(conductor);
    EXPECT_EQ(s.areaLightCount(), 1);
    EXPECT_TRUE(s.anythingMoves());
}

TEST(SceneFiles, OnlyTheDefaultSceneApproximatesAnything) {
    // default.pbrt uses pbrt's named gold spectra (an approximation, by design);
    // the others stay inside the exact subset and load with strict checking.
    for (const char* file : {"motion_balls.pbrt", "pool_dof.pbrt", "soft_shadows.pbrt", "pinhole_static.pbrt"}) {
        SCOPED_TRACE(file);
        EXPECT_NO_THROW(loadScene(std::string(KDAR_SOURCE_DIR) + "/scenes/" + file, LoadOptions{true}));
    }
    Scene s = load("default.pbrt");
    ASSERT_FALSE(s.approximations.empty());
    EXPECT_NE(s.approximations[0].find("default.pbrt:"), std::string::npos) << s.approximations[0];
}
