// tracer_closed_form_test.cpp — ray–primitive, BVH and camera results with
// known answers (unit sphere distances, barycentrics, camera centre ray,
// thin-lens focus), through the shared tracer and Embree.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "kdar/error.h"
#include "scene/transform.h"
#include "tracer/bvh_build.h"
#include "tracer/embree_tracer.h"
#include "tracer/gpu_scene.h"
#include "tracer/shared_tracer.h"

namespace kdar {
namespace {

using shader::TrHit;
using shader::TrRay;

Shape sphereShape(float radius, const glm::mat4& start, const glm::mat4& end) {
    Shape s;
    s.kind = ShapeKind::Sphere;
    s.radius = radius;
    s.objectToWorld.start = start;
    s.objectToWorld.end = end;
    return s;
}

TrRay makeRay(glm::vec3 o, glm::vec3 d, float time = 0.0f) {
    TrRay r;
    r.o = o;
    r.d = d;
    r.tmin = 0.0f;
    r.tmax = TR_INF_T;
    r.time = time;
    return r;
}

struct Both {
    Scene scene;
    GpuScene gpu;
    SharedTracer shared;
    EmbreeTracer embree;
    explicit Both(const Scene& s, bool moving = false)
        : scene(s), gpu(buildGpuScene(scene, makeRenderSpace(moving, false, false), 64, 64)), shared(gpu),
          embree(scene, gpu) {}
};

TEST(TracerClosedForm, UnitSphereHitAtDistanceMinusOne) {
    Scene scene;
    scene.materials.push_back(Material{});
    scene.shapes.push_back(sphereShape(1.0f, glm::mat4(1.0f), glm::mat4(1.0f)));
    Both b(scene);
    for (float D : {1.5f, 3.0f, 10.0f, 100.0f, 1000.0f}) {
        TrHit hs, he;
        ASSERT_TRUE(b.shared.closest(makeRay({0.0f, 0.0f, -D}, {0.0f, 0.0f, 1.0f}), hs));
        ASSERT_TRUE(b.embree.closest(makeRay({0.0f, 0.0f, -D}, {0.0f, 0.0f, 1.0f}), he));
        EXPECT_NEAR(hs.t, D - 1.0f, 1e-6f * D) << D;
        EXPECT_NEAR(he.t, D - 1.0f, 1e-5f * D) << D;
        // Off axis: t = D - sqrt(1 - r^2).
        glm::vec3 o(0.3f, 0.4f, -D);
        ASSERT_TRUE(b.shared.closest(makeRay(o, {0.0f, 0.0f, 1.0f}), hs));
        EXPECT_NEAR(hs.t, D - std::sqrt(1.0f - 0.25f), 1e-6f * D);
    }
    // From inside: the far root.
    TrHit h;
    ASSERT_TRUE(b.shared.closest(makeRay({0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}), h));
    EXPECT_NEAR(h.t, 1.0f, 1e-6f);
    // Unnormalised direction: t in units of |d|.
    ASSERT_TRUE(b.shared.closest(makeRay({0.0f, 0.0f, -5.0f}, {0.0f, 0.0f, 2.0f}), h));
    EXPECT_NEAR(h.t, 2.0f, 1e-6f);
    EXPECT_FALSE(b.shared.closest(makeRay({0.0f, 1.01f, -5.0f}, {0.0f, 0.0f, 1.0f}), h));
    EXPECT_EQ(h.inst, TR_NONE);
}

TEST(TracerClosedForm, MovingSphereFollowsTheMotionRule) {
    Scene scene;
    scene.materials.push_back(Material{});
    // Translate by +2 x and scale ×2 over [0, 1]: at time 0.5 centre x = 1, radius 1.5.
    scene.shapes.push_back(sphereShape(1.0f, glm::mat4(1.0f), pbrtTranslate({2.0f, 0.0f, 0.0f}) * pbrtScale(glm::vec3(2.0f))));
    Both b(scene, true);
    for (float time : {0.0f, 0.25f, 0.5f, 1.0f}) {
        float cx = 2.0f * time, r = 1.0f + time;
        TrHit hs, he;
        ASSERT_TRUE(b.shared.closest(makeRay({cx, 0.0f, -10.0f}, {0.0f, 0.0f, 1.0f}, time), hs));
        ASSERT_TRUE(b.embree.closest(makeRay({cx, 0.0f, -10.0f}, {0.0f, 0.0f, 1.0f}, time), he));
        EXPECT_NEAR(hs.t, 10.0f - r, 1e-5f) << time;
        EXPECT_NEAR(he.t, 10.0f - r, 1e-4f) << time;
    }
}

TEST(TracerClosedForm, TriangleBarycentrics) {
    Scene scene;
    scene.materials.push_back(Material{});
    Shape s;
    s.mesh.positions = {{0.0f, 0.0f, 5.0f}, {2.0f, 0.0f, 5.0f}, {0.0f, 3.0f, 5.0f}};
    s.mesh.triangles = {{0u, 1u, 2u}};
    scene.shapes.push_back(s);
    Both b(scene);
    for (glm::vec2 uv : {glm::vec2(0.25f, 0.5f), glm::vec2(0.1f, 0.1f), glm::vec2(0.6f, 0.3f)}) {
        glm::vec3 p = glm::vec3(0.0f, 0.0f, 5.0f) + uv.x * glm::vec3(2.0f, 0.0f, 0.0f) + uv.y * glm::vec3(0.0f, 3.0f, 0.0f);
        TrHit hs, he;
        ASSERT_TRUE(b.shared.closest(makeRay({0.0f, 0.0f, 0.0f}, p), hs));
        ASSERT_TRUE(b.embree.closest(makeRay({0.0f, 0.0f, 0.0f}, p), he));
        EXPECT_NEAR(hs.t, 1.0f, 1e-6f);
        EXPECT_NEAR(hs.u, uv.x, 1e-6f);
        EXPECT_NEAR(hs.v, uv.y, 1e-6f);
        EXPECT_NEAR(he.u, uv.x, 1e-5f);
        EXPECT_NEAR(he.v, uv.y, 1e-5f);
        EXPECT_EQ(hs.prim, 0u);
    }
    TrHit h;
    EXPECT_FALSE(b.shared.closest(makeRay({0.0f, 0.0f, 0.0f}, {1.5f, 1.5f, 5.0f}), h));  // u + v > 1
}

TEST(TracerClosedForm, BvhHoldsEveryTriangleOnceAndNests) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(-5.0f, 5.0f);
    std::vector<glm::vec3> pos;
    std::vector<glm::uvec3> tris;
    for (uint32_t i = 0; i < 2000; ++i) {
        for (int v = 0; v < 3; ++v) pos.push_back({U(rng), U(rng), U(rng)});
        tris.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    BvhBuild b = buildTriangleBvh(pos, tris);
    std::multiset<uint32_t> seen(b.order.begin(), b.order.end());
    ASSERT_EQ(seen.size(), tris.size());
    for (uint32_t i = 0; i < tris.size(); ++i) EXPECT_EQ(seen.count(i), 1u);
    EXPECT_LT(b.depth, TR_BVH_STACK);
    size_t leafPrims = 0;
    for (size_t n = 0; n < b.nodes.size(); ++n) {
        const auto& node = b.nodes[n];
        if (node.meta.y > 0) {
            leafPrims += node.meta.y;
            EXPECT_LE(node.meta.y, 4u);
            for (uint32_t k = 0; k < node.meta.y; ++k)
                for (int v = 0; v < 3; ++v) {
                    glm::vec3 p = pos[tris[b.order[node.meta.x + k]][v]];
                    EXPECT_TRUE(glm::all(glm::lessThanEqual(glm::vec3(node.lo), p)) &&
                                glm::all(glm::lessThanEqual(p, glm::vec3(node.hi))));
                }
        } else {
            const auto& l = b.nodes[n + 1];
            const auto& r = b.nodes[node.meta.x];
            EXPECT_TRUE(glm::all(glm::lessThanEqual(glm::vec3(node.lo), glm::vec3(l.lo))));
            EXPECT_TRUE(glm::all(glm::lessThanEqual(glm::vec3(r.hi), glm::vec3(node.hi))));
        }
    }
    EXPECT_EQ(leafPrims, tris.size());
}

TEST(TracerClosedForm, AffineInverseAndNlerpMotion) {
    AnimatedTransform at;
    at.start = pbrtTranslate({1.0f, 2.0f, 3.0f}) * pbrtRotate(30.0f, {0.0f, 1.0f, 0.0f}) * pbrtScale({1.0f, 2.0f, 0.5f});
    at.end = pbrtTranslate({3.0f, 2.0f, 1.0f}) * pbrtRotate(90.0f, {0.0f, 1.0f, 0.0f}) * pbrtScale({1.0f, 2.0f, 0.5f});
    shader::GpuMotion m = toGpuMotion(at);
    // Ends reproduce the matrices; the middle rotates 60° about y (nlerp: same arc).
    for (float time : {0.0f, 1.0f}) {
        shader::TrXform x = shader::trMotionAt(m, time);
        glm::mat4 ref = time == 0.0f ? at.start : at.end;
        glm::vec3 p(0.3f, -0.7f, 1.1f);
        glm::vec3 w = shader::trXfPoint(x.fwd, p);
        glm::vec3 wr = glm::vec3(ref * glm::vec4(p, 1.0f));
        EXPECT_LT(glm::length(w - wr), 1e-5f);
        EXPECT_LT(glm::length(shader::trXfPoint(x.inv, w) - p), 1e-5f);
    }
    shader::TrXform mid = shader::trMotionAt(m, 0.5f);
    glm::vec3 ax = shader::trXfVector(mid.fwd, {1.0f, 0.0f, 0.0f});  // x axis of scale 1, rotated 60°
    EXPECT_NEAR(ax.x, std::cos(60.0f * 3.14159265f / 180.0f), 1e-5f);
    EXPECT_NEAR(ax.z, -std::sin(60.0f * 3.14159265f / 180.0f), 1e-5f);
    glm::vec3 t = shader::trXfPoint(mid.fwd, {0.0f, 0.0f, 0.0f});
    EXPECT_NEAR(t.x, 2.0f, 1e-6f);
    EXPECT_NEAR(t.z, 2.0f, 1e-6f);
}

struct CameraFixture {
    shader::GpuCamera cam;
    CameraFixture(float lensRadius, float focal, int w, int h) {
        Scene scene;
        scene.camera.fovDegrees = 60.0f;
        scene.camera.lensRadius = lensRadius;
        scene.camera.focalDistance = focal;
        cam = buildGpuScene(scene, makeRenderSpace(false, lensRadius > 0.0f, false), w, h).camera;
    }
};

// pbrt's cropwindow: the cropped image's rays are the whole film's rays
// through the same film points (bit for bit: the window's corner and size are
// dyadic), with the whole film's aspect; raster projection inverts them in
// the cropped image's pixels (velocity).
TEST(TracerClosedForm, ACropWindowSeesTheWholeFilmsRaysThroughItsPixels) {
    Scene scene;
    scene.camera.fovDegrees = 50.0f;
    scene.film.width = 128;
    scene.film.height = 64;
    const shader::GpuCamera full = buildGpuScene(scene, makeRenderSpace(false, false, false), 128, 64).camera;
    scene.film.cropX = 32;
    scene.film.cropY = 16;
    scene.film.cropWidth = 64;
    scene.film.cropHeight = 32;
    const shader::GpuCamera crop = buildGpuScene(scene, makeRenderSpace(false, false, false), 64, 32).camera;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    for (int i = 0; i < 1000; ++i) {
        const float sx = U(rng), sy = U(rng);
        glm::vec3 dcCrop, dcFull;
        const TrRay a = shader::trCameraRay(crop, sx, sy, 0.5f, 0.5f, 0.0f, dcCrop);
        const TrRay b = shader::trCameraRay(full, 0.25f + sx * 0.5f, 0.25f + sy * 0.5f, 0.5f, 0.5f, 0.0f, dcFull);
        ASSERT_EQ(a.d, b.d) << sx << " " << sy;
        glm::vec2 raster;
        ASSERT_TRUE(shader::trProjectToRaster(crop, a.o + a.d * 3.0f, 0.0f, raster));
        EXPECT_NEAR(raster.x, sx * 64.0f, 1e-3f);
        EXPECT_NEAR(raster.y, sy * 32.0f, 1e-3f);
    }
}

TEST(TracerClosedForm, CameraCentreRayLooksDownPlusZ) {
    CameraFixture f(0.0f, 1e6f, 64, 48);
    glm::vec3 dc;
    TrRay r = shader::trCameraRay(f.cam, 0.5f, 0.5f, 0.5f, 0.5f, 0.0f, dc);
    EXPECT_EQ(r.d, glm::vec3(0.0f, 0.0f, 1.0f));
    EXPECT_EQ(r.o, glm::vec3(0.0f));
    // Shorter axis (y, 48 px) spans the fov: the top edge is 30° up; x spans 4/3 as much.
    r = shader::trCameraRay(f.cam, 0.5f, 0.0f, 0.5f, 0.5f, 0.0f, dc);
    EXPECT_NEAR(r.d.y / r.d.z, std::tan(30.0 * 3.14159265358979 / 180.0), 1e-6);
    r = shader::trCameraRay(f.cam, 0.0f, 0.5f, 0.5f, 0.5f, 0.0f, dc);
    EXPECT_NEAR(r.d.x / r.d.z, -4.0 / 3.0 * std::tan(30.0 * 3.14159265358979 / 180.0), 1e-6);
    // Projection inverts the camera ray: back to the raster position.
    glm::vec2 raster;
    ASSERT_TRUE(shader::trProjectToRaster(f.cam, r.o + 5.0f * r.d, 0.0f, raster));
    EXPECT_NEAR(raster.x, 0.0f, 1e-4f);
    EXPECT_NEAR(raster.y, 24.0f, 1e-4f);
}

TEST(TracerClosedForm, ThinLensRaysConvergeAtTheFocalDistance) {
    const float focal = 7.0f;
    CameraFixture f(0.5f, focal, 64, 64);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    for (int px = 0; px < 20; ++px) {
        float sx = U(rng), sy = U(rng);
        glm::vec3 dc, ref;
        TrRay pin = shader::trCameraRay(f.cam, sx, sy, 0.5f, 0.5f, 0.0f, dc);  // lens centre
        ref = pin.o + pin.d * ((focal - pin.o.z) / pin.d.z);
        for (int k = 0; k < 20; ++k) {
            TrRay r = shader::trCameraRay(f.cam, sx, sy, U(rng), U(rng), 0.0f, dc);
            EXPECT_LE(std::sqrt(r.o.x * r.o.x + r.o.y * r.o.y), 0.5f * (1.0f + 1e-6f));
            EXPECT_NEAR(r.o.z, 0.0f, 0.0f);
            glm::vec3 p = r.o + r.d * ((focal - r.o.z) / r.d.z);
            EXPECT_LT(glm::length(p - ref), 1e-5f * focal);
        }
    }
}

TEST(TracerClosedForm, WarpsStayOnTheirDomains) {
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    double meanZ = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        float u = U(rng), v = U(rng);
        glm::vec2 d = shader::trConcentricDisk(u, v);
        EXPECT_LE(d.x * d.x + d.y * d.y, 1.0f + 1e-6f);
        glm::vec3 s = shader::trUniformSphere(u, v);
        EXPECT_NEAR(glm::length(s), 1.0f, 1e-5f);
        meanZ += s.z;
        glm::vec3 c = shader::trCosineHemisphere(u, v);
        EXPECT_GE(c.z, 0.0f);
    }
    EXPECT_NEAR(meanZ / n, 0.0, 0.02);
    glm::vec2 sc = shader::trSinCosQuarter(0.785398163f);
    EXPECT_NEAR(sc.x, std::sin(0.785398163), 2e-7);
    EXPECT_NEAR(sc.y, std::cos(0.785398163), 2e-7);
}

}  // namespace
}  // namespace kdar

namespace kdar {
namespace {

// Embree aborts the process (an assertion in its release build) on a ray with
// a coordinate beyond 1.844e18; kdar's Embree tracer refuses it with an Error
// the command line reports, and still traces the largest accepted origin.
TEST(TracerClosedForm, EmbreeRefusesRaysBeyondItsRangeWithAnError) {
    Scene scene;
    scene.materials.push_back(Material{});
    scene.shapes.push_back(sphereShape(1.0f, glm::mat4(1.0f), glm::mat4(1.0f)));
    Both b(scene);
    TrHit h;
    EXPECT_THROW(b.embree.closest(makeRay({1e19f, 0.0f, -5.0f}, {0.0f, 0.0f, 1.0f}), h), Error);
    EXPECT_THROW(b.embree.occluded(makeRay({0.0f, 0.0f, -5.0f}, {0.0f, NAN, 1.0f})), Error);
    EXPECT_THROW(b.embree.closest(makeRay({0.0f, 0.0f, -5.0f}, {0.0f, 0.0f, INFINITY}), h), Error);
    EXPECT_FALSE(b.embree.closest(makeRay({1.8e18f, 0.0f, -5.0f}, {0.0f, 0.0f, 1.0f}), h));
    ASSERT_TRUE(b.embree.closest(makeRay({0.0f, 0.0f, -5.0f}, {0.0f, 0.0f, 1.0f}), h));
    EXPECT_NEAR(h.t, 4.0f, 1e-5f);
}

}  // namespace
}  // namespace kdar
