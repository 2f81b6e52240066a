// tracer_shading_test.cpp — the scene integrand: closed-form lighting (point,
// infinite, area quad, area sphere), screen velocity on moving vs static
// geometry, finiteness, and shared-vs-Embree agreement of whole samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "scene/transform.h"
#include "tracer/scene_integrand.h"
#include "tracer/synthetic_scene.h"

namespace kdar {
namespace {

const double kPi = 3.14159265358979323846;

Shape quad(float half, float y, bool facingDown) {
    Shape s;
    s.mesh.positions = {{-half, y, -half}, {half, y, -half}, {half, y, half}, {-half, y, half}};
    // cross(p1-p0, p2-p0) points -y for (0,1,2),(0,2,3); reversed winding points +y.
    if (facingDown) s.mesh.triangles = {{0u, 1u, 2u}, {0u, 2u, 3u}};
    else s.mesh.triangles = {{0u, 2u, 1u}, {0u, 3u, 2u}};
    return s;
}

void lookAt(Scene& scene, glm::vec3 eye, glm::vec3 at, glm::vec3 up) {
    glm::mat4 m(1.0f);
    ASSERT_TRUE(pbrtLookAt(eye, at, up, m));
    scene.camera.cameraToWorld.start = scene.camera.cameraToWorld.end = glm::inverse(m);
}

// A diffuse ground plane y = 0 seen from straight above.
Scene groundScene(glm::vec3 reflectance, float eyeHeight) {
    Scene scene;
    Material m;
    m.reflectance = reflectance;
    scene.materials.push_back(m);
    scene.shapes.push_back(quad(50.0f, 0.0f, false));
    lookAt(scene, {0.0f, eyeHeight, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
    return scene;
}

SampleValue evalOne(const Integrand& f, std::vector<float> point) {
    SampleValue v;
    f.evaluate(point.data(), 1, &v);
    return v;
}

// Mean over an n × n stratified grid of (ls, lt) at the image centre.
glm::dvec3 meanOverLight(const Integrand& f, int n) {
    std::vector<float> pts;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) pts.insert(pts.end(), {0.5f, 0.5f, (i + 0.5f) / n, (j + 0.5f) / n});
    std::vector<SampleValue> out(size_t(n) * n);
    f.evaluate(pts.data(), out.size(), out.data());
    glm::dvec3 sum(0.0);
    for (const SampleValue& v : out) sum += glm::dvec3(v.rgb[0], v.rgb[1], v.rgb[2]);
    return sum / double(out.size());
}

TEST(TracerShading, DiffusePlaneUnderPointLight) {
    glm::vec3 R(0.5f, 0.25f, 0.8f), I(10.0f, 20.0f, 30.0f), lp(1.0f, 3.0f, 0.5f);
    Scene scene = groundScene(R, 5.0f);
    Light l;
    l.kind = LightKind::Point;
    l.position = lp;
    l.radiance = I;
    scene.lights.push_back(l);
    auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    SampleValue v = evalOne(*f, {0.5f, 0.5f});
    double r2 = double(lp.x) * lp.x + double(lp.y) * lp.y + double(lp.z) * lp.z;
    double cosT = lp.y / std::sqrt(r2);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(v.rgb[c], R[c] / kPi * I[c] * cosT / r2, 1e-5 * R[c] / kPi * I[c] * cosT / r2);
    EXPECT_NEAR(v.depth, 5.0f, 1e-5f);
    EXPECT_EQ(v.velocity[0], 0.0f);
    // Embree runs the same shading: same answer.
    auto g = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), TracerKind::Embree, 32, 32);
    SampleValue w = evalOne(*g, {0.5f, 0.5f});
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(w.rgb[c], v.rgb[c], 1e-5f * v.rgb[c]);
    // A light below the plane does not light it.
    scene.lights[0].position = glm::vec3(1.0f, -3.0f, 0.5f);
    auto h = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    EXPECT_EQ(evalOne(*h, {0.5f, 0.5f}).rgb[0], 0.0f);
}

TEST(TracerShading, DiffusePlaneUnderConstantSkyReflectsRTimesL) {
    glm::vec3 R(0.5f, 0.25f, 0.8f), L(1.0f, 2.0f, 3.0f);
    Scene scene = groundScene(R, 5.0f);
    Light l;
    l.kind = LightKind::Infinite;
    l.radiance = L;
    scene.lights.push_back(l);
    auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    for (float x : {0.3f, 0.5f, 0.7f}) {
        SampleValue v = evalOne(*f, {x, 0.5f});
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(v.rgb[c], R[c] * L[c], 1e-5f * R[c] * L[c]);
    }
    // The sky seen directly (a camera looking up, away from the plane).
    lookAt(scene, {0.0f, 5.0f, 0.0f}, {0.0f, 10.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
    auto g = makeSceneIntegrand(scene, makeRenderSpace(false, false, false), TracerKind::Shared, 32, 32);
    SampleValue v = evalOne(*g, {0.5f, 0.5f});
    EXPECT_EQ(v.rgb[2], 3.0f);
    EXPECT_TRUE(std::isinf(v.depth));
}

TEST(TracerShading, AreaQuadLightMatchesTheFormFactor) {
    glm::vec3 R(0.5f, 0.5f, 0.5f), L(2.0f, 1.0f, 0.5f);
    Scene scene = groundScene(R, 0.5f);  // eye between plane and light
    Shape light = quad(1.0f, 1.0f, true);
    light.emission = L;
    scene.shapes.push_back(light);
    for (TracerKind kind : {TracerKind::Shared, TracerKind::Embree}) {
        auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, true), kind, 32, 32);
        glm::dvec3 mean = meanOverLight(*f, 128);
        // Point to a parallel 2×2 square at height 1, centred: four corner rectangles, A = B = 1.
        double a = 1.0, s = std::sqrt(1.0 + a * a);
        double F = 4.0 / (2.0 * kPi) * 2.0 * (a / s * std::atan(a / s));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], R[c] * L[c] * F, 3e-3 * R[c] * L[c] * F) << c;
    }
}

TEST(TracerShading, AreaSphereLightMatchesSolidAngle) {
    glm::vec3 R(0.8f, 0.8f, 0.8f), L(3.0f, 3.0f, 3.0f);
    const float a = 0.5f, d = 3.0f;
    Scene scene = groundScene(R, 1.0f);
    Shape s;
    s.kind = ShapeKind::Sphere;
    s.radius = a;
    s.objectToWorld.start = s.objectToWorld.end = pbrtTranslate({0.0f, d, 0.0f});
    s.emission = L;
    scene.shapes.push_back(s);
    auto f = makeSceneIntegrand(scene, makeRenderSpace(false, false, true), TracerKind::Shared, 32, 32);
    glm::dvec3 mean = meanOverLight(*f, 256);
    double expected = double(R.x) * L.x * (a / d) * (a / d);  // R/pi · pi L sin^2(alpha)
    EXPECT_NEAR(mean.x, expected, 0.01 * expected);
}

TEST(TracerShading, MovingSphereHasVelocityStaticGroundHasNone) {
    Scene scene;
    scene.materials.push_back(Material{});
    Shape ground = quad(50.0f, -1.0f, false);
    scene.shapes.push_back(ground);
    Shape ball;
    ball.kind = ShapeKind::Sphere;
    ball.radius = 1.0f;
    ball.objectToWorld.start = glm::mat4(1.0f);
    ball.objectToWorld.end = pbrtTranslate({1.0f, 0.0f, 0.0f});
    scene.shapes.push_back(ball);
    Light l;
    l.kind = LightKind::Point;
    l.position = {0.0f, 5.0f, -5.0f};
    l.radiance = glm::vec3(50.0f);
    scene.lights.push_back(l);
    lookAt(scene, {0.0f, 0.0f, -10.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    scene.camera.fovDegrees = 45.0f;
    const int W = 64, H = 64;
    for (TracerKind kind : {TracerKind::Shared, TracerKind::Embree}) {
        auto f = makeSceneIntegrand(scene, makeRenderSpace(true, false, false), kind, W, H);
        SampleValue onBall = evalOne(*f, {0.5f, 0.5f, 0.5f});
        // The hit point moves 1 unit along camera x at camera depth z: 1/z / tan(22.5°) · W/2 pixels.
        double expected = 1.0 / onBall.depth / std::tan(22.5 * kPi / 180.0) * 0.5 * W;
        EXPECT_NEAR(onBall.velocity[0], expected, 1e-3 * expected);
        EXPECT_NEAR(onBall.velocity[1], 0.0f, 1e-3f);
        SampleValue onGround = evalOne(*f, {0.5f, 0.97f, 0.5f});
        EXPECT_TRUE(std::isfinite(onGround.depth));
        EXPECT_EQ(onGround.velocity[0], 0.0f);
        EXPECT_EQ(onGround.velocity[1], 0.0f);
    }
}

TEST(TracerShading, RandomSamplesAreFiniteAndTracersAgree) {
    SyntheticSceneOptions o;
    o.moving = true;
    Scene scene = makeSyntheticScene(o);
    scene.camera.lensRadius = 0.2f;
    scene.camera.focalDistance = 15.0f;
    Light sky;
    sky.kind = LightKind::Infinite;
    sky.radiance = glm::vec3(0.3f);
    scene.lights.push_back(sky);
    RenderSpace space = makeRenderSpace(true, true, true);
    ASSERT_EQ(space.D(), 7);
    auto fs = makeSceneIntegrand(scene, space, TracerKind::Shared, 64, 48, 3u);
    auto fe = makeSceneIntegrand(scene, space, TracerKind::Embree, 64, 48, 3u);
    const int n = 20000;
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<float> pts(size_t(n) * 7);
    for (float& p : pts) p = U(rng);
    std::vector<SampleValue> a(n), b(n);
    fs->evaluate(pts.data(), n, a.data());
    fe->evaluate(pts.data(), n, b.data());
    int agree = 0, hits = 0, lit = 0;
    for (int i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
            ASSERT_TRUE(std::isfinite(a[i].rgb[c]) && a[i].rgb[c] >= 0.0f) << i;
            ASSERT_TRUE(std::isfinite(b[i].rgb[c]) && b[i].rgb[c] >= 0.0f) << i;
        }
        ASSERT_TRUE(a[i].depth > 0.0f && !std::isnan(a[i].depth));
        ASSERT_TRUE(std::isfinite(a[i].velocity[0]) && std::isfinite(a[i].velocity[1]));
        hits += std::isfinite(a[i].depth);
        lit += std::isfinite(a[i].depth) && a[i].rgb[0] > 0.0f;
        bool same = true;
        for (int c = 0; c < 3; ++c) same &= std::fabs(a[i].rgb[c] - b[i].rgb[c]) <= 1e-3f * (a[i].rgb[c] + 1e-3f);
        agree += same;
    }
    std::printf("  %d samples: %d hits, %d hits lit, shared/Embree agree on %d\n", n, hits, lit, agree);
    EXPECT_GT(hits, n / 10);
    EXPECT_GT(lit, n / 100);
    EXPECT_GE(agree, int(0.995 * n));
}

// evaluateRadiance (what the pixel samplers and the kd-tree's direct darts
// call) skips the screen velocity and nothing else: the same radiance and
// depth bits as evaluate, on both tracers, on a scene whose objects move.
TEST(TracerShading, RadianceOnlyIsTheSameBitsWithoutTheVelocity) {
    SyntheticSceneOptions o;
    o.moving = true;
    Scene scene = makeSyntheticScene(o);
    RenderSpace space = makeRenderSpace(true, false, false);
    const int n = 4000;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<float> pts(size_t(n) * 3);
    for (float& p : pts) p = U(rng);
    for (TracerKind kind : {TracerKind::Shared, TracerKind::Embree}) {
        auto f = makeSceneIntegrand(scene, space, kind, 64, 48, 3u);
        std::vector<SampleValue> full(n), radiance(n);
        f->evaluate(pts.data(), n, full.data());
        f->evaluateRadiance(pts.data(), n, radiance.data());
        int moving = 0;
        for (int i = 0; i < n; ++i) {
            for (int c = 0; c < 3; ++c) ASSERT_EQ(std::memcmp(&full[i].rgb[c], &radiance[i].rgb[c], 4), 0) << i;
            ASSERT_EQ(std::memcmp(&full[i].depth, &radiance[i].depth, 4), 0) << i;
            EXPECT_EQ(radiance[i].velocity[0], 0.0f);
            EXPECT_EQ(radiance[i].velocity[1], 0.0f);
            moving += full[i].velocity[0] != 0.0f || full[i].velocity[1] != 0.0f;
        }
        EXPECT_GT(moving, n / 50) << "the scene must move for the comparison to mean anything";
    }
}

}  // namespace
}  // namespace kdar
