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
        {"street.pbrt", "x y t u v"},        {"detailed_dof.pbrt", "x y u v"},
    };
    for (const Expect& e : all) {
        SCOPED_TRACE(e.file);
        Scene s = load(e.file);
        EXPECT_EQ(dimList(deriveRenderSpace(s)), e.dims);
        // Small scenes, except the detailed mesh that stands in for the paper's dragon.
        if (std::string(e.file) == "detailed_dof.pbrt") {
            EXPECT_GE(s.triangleCount(), 20000u);
        } else {
            EXPECT_LT(s.triangleCount(), 5000u);
        }
        EXPECT_GT(s.shapes.size(), 0u);
        EXPECT_LE(size_t(s.film.width) * size_t(s.film.height), size_t(300 * 300));
    }
}

// street.pbrt: the car (the shapes nearest the camera, above the road) is
// static and in focus; the buildings move. Nothing else moves.
TEST(SceneFiles, StreetHasAStaticCarInFocusAndAMovingBackground) {
    Scene s = load("street.pbrt");
    glm::mat4 w2c = glm::inverse(s.camera.cameraToWorld.start);
    int moving = 0, staticNear = 0;
    for (const Shape& sh : s.shapes) {
        const float z = (w2c * interpolate(sh.objectToWorld, 0.0f) * glm::vec4(0, 0, 0, 1)).z;
        if (sh.objectToWorld.animated()) {
            ++moving;
            EXPECT_GT(z, s.camera.focalDistance + 5.0f) << "only the background moves";
        } else if (sh.mesh.triangles.size() != 2) {
            ++staticNear;
            EXPECT_NEAR(z, s.camera.focalDistance + 0.8f, 1.0f) << "the car is near the focal plane";
        }
    }
    EXPECT_EQ(moving, 4);
    EXPECT_EQ(staticNear, 4);  // body, cabin, two wheels
    EXPECT_FALSE(s.camera.cameraToWorld.animated());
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

TEST(SceneFiles, EveryBundledSceneLoadsWithStrictChecking) {
    // Inside the exact subset: nothing approximated, so the README's first
    // command prints no warning (default.pbrt writes pbrt's gold at kdar's
    // channel wavelengths as RGB rather than naming the spectra).
    for (const char* file : {"default.pbrt", "motion_balls.pbrt", "pool_dof.pbrt", "soft_shadows.pbrt",
                             "pinhole_static.pbrt", "street.pbrt", "detailed_dof.pbrt"}) {
        SCOPED_TRACE(file);
        EXPECT_NO_THROW(loadScene(std::string(KDAR_SOURCE_DIR) + "/scenes/" + file, LoadOptions{true}));
        EXPECT_TRUE(load(file).approximations.empty());
    }
}
