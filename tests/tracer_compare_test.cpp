// tracer_compare_test.cpp — the shared BVH tracer against Embree on 100k+
// random rays (random origins, directions and times), static and moving scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "green_mean.h"
#include "tracer/embree_tracer.h"
#include "tracer/gpu_scene.h"
#include "tracer/shared_tracer.h"
#include "tracer/synthetic_scene.h"

namespace kdar {
namespace {

struct Agreement {
    int rays = 0, hits = 0, sameHit = 0, tOk = 0, sameOccl = 0;
};

Agreement compareTracers(const Scene& scene, bool moving, int rays, std::uint32_t seed) {
    GpuScene gpu = buildGpuScene(scene, makeRenderSpace(moving, false, scene.areaLightCount() > 0), 64, 64);
    SharedTracer shared(gpu);
    EmbreeTracer embree(scene, gpu);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(-1.0f, 1.0f);
    std::normal_distribution<float> N(0.0f, 1.0f);
    Agreement a;
    int printed = 0;
    for (int i = 0; i < rays; ++i) {
        shader::TrRay r;
        r.o = glm::vec3(9.0f * U(rng), 9.0f * U(rng), 9.0f * U(rng));
        // Aimed at a random point of the scene's core, so that most rays hit something.
        glm::vec3 target(4.0f * U(rng), 4.0f * U(rng), 4.0f * U(rng));
        r.d = i % 4 == 0 ? glm::normalize(glm::vec3(N(rng), N(rng), N(rng))) : glm::normalize(target - r.o);
        r.tmin = 0.0f;
        r.tmax = TR_INF_T;
        r.time = 0.5f + 0.5f * U(rng);
        shader::TrHit hs, he;
        bool bs = shared.closest(r, hs), be = embree.closest(r, he);
        ++a.rays;
        a.hits += bs;
        bool same = bs == be && (!bs || (hs.inst == he.inst && hs.prim == he.prim));
        if (same) {
            ++a.sameHit;
            float tol = 1e-4f * std::max(std::max(hs.t, he.t), 1e-2f);
            if (!bs || std::fabs(hs.t - he.t) <= tol) ++a.tOk;
            else if (printed++ < 10)
                std::printf("  t differs: ray %d inst %u prim %u shared t=%.9g embree t=%.9g\n", i, hs.inst, hs.prim,
                            hs.t, he.t);
        } else if (printed++ < 10) {
            std::printf("  hit differs: ray %d o=(%g,%g,%g) d=(%g,%g,%g) time=%g: shared %s inst %u prim %u t=%.9g | "
                        "embree %s inst %u prim %u t=%.9g\n",
                        i, r.o.x, r.o.y, r.o.z, r.d.x, r.d.y, r.d.z, r.time, bs ? "hit" : "miss", hs.inst, hs.prim,
                        hs.t, be ? "hit" : "miss", he.inst, he.prim, he.t);
        }
        // Occlusion over the first half of the segment to the closest hit (or a fixed length).
        shader::TrRay sr = r;
        sr.tmax = bs ? hs.t * (i % 2 ? 0.5f : 1.5f) : 20.0f;
        if (shared.occluded(sr) == embree.occluded(sr)) ++a.sameOccl;
    }
    std::printf("  %d rays (%d hit): same hit %d, t within 1e-4 %d, same occlusion %d (Embree exact-motion instances %d, "
                "sampled %d)\n",
                a.rays, a.hits, a.sameHit, a.tOk, a.sameOccl, embree.exactMotionCount(), embree.sampledMotionCount());
    return a;
}

void expectAgreement(const Agreement& a) {
    EXPECT_GT(a.hits, a.rays / 3);  // a comparison of misses only would prove nothing
    EXPECT_GE(double(a.sameHit), 0.9999 * a.rays);
    EXPECT_GE(double(a.tOk), 0.9999 * a.rays);
    EXPECT_GE(double(a.sameOccl), 0.9999 * a.rays);
}

TEST(TracerCompare, StaticSceneSharedMatchesEmbree) {
    SyntheticSceneOptions o;
    o.triangles = 400;
    o.spheres = 60;
    o.seed = 7;
    Scene scene = makeSyntheticScene(o);
    expectAgreement(compareTracers(scene, false, 100000, 11));
}

TEST(TracerCompare, MovingSceneSharedMatchesEmbree) {
    SyntheticSceneOptions o;
    o.triangles = 400;
    o.spheres = 60;
    o.moving = true;  // translation + scaling: Embree's matrix lerp is our rule exactly
    o.seed = 8;
    Scene scene = makeSyntheticScene(o);
    ASSERT_TRUE(scene.anythingMoves());
    expectAgreement(compareTracers(scene, true, 100000, 12));
}

TEST(TracerCompare, RotatingSceneAgreesApproximately) {
    // Embree samples our nlerp rule at 129 steps: not exact, so only most rays agree.
    SyntheticSceneOptions o;
    o.triangles = 200;
    o.spheres = 20;
    o.moving = true;
    o.rotating = true;
    o.seed = 9;
    Scene scene = makeSyntheticScene(o);
    Agreement a = compareTracers(scene, true, 20000, 13);
    EXPECT_GE(double(a.sameHit), 0.99 * a.rays);
}

// An area light whose rotation changes over the shutter (Embree samples our
// rule at its most time steps): its shadow rays must not meet Embree's
// interpolated instance short of the point our rule sampled on it. With 33
// steps Embree's image was 1.5 % dark here (a helper's review, session 11).
TEST(TracerCompare, ARotatingAreaLightIsAsBrightInBothTracers) {
    const std::string text =
        "LookAt 0 0 1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 4\n"
        "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
        "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-0.1 -0.1 0  0.1 -0.1 0  0.1 0.1 0  -0.1 0.1 0] \"integer indices\" [0 1 2 0 2 3]\n"
        "AttributeBegin\nActiveTransform StartTime\nTranslate 0 0 2\nRotate 90 0 1 0\n"
        "ActiveTransform EndTime\nTranslate 0 0 2\nRotate 90 0 1 0\nRotate 120 1 0 0\nScale 1 0.5 1\n"
        "ActiveTransform All\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n"
        "Shape \"cylinder\" \"float radius\" 0.5 \"float zmin\" -2 \"float zmax\" 2 \"float phimax\" 180\n"
        "AttributeEnd\n";
    const test::Mean shared = test::greenMean(text, "rotating.pbrt", 1024, TracerKind::Shared, 3);
    const test::Mean embree = test::greenMean(text, "rotating.pbrt", 1024, TracerKind::Embree, 3);
    ASSERT_GT(shared.value, 0.03);
    EXPECT_NEAR(embree.value / shared.value, 1.0, 0.004)
        << "shared " << shared.value << " ± " << shared.standardError << ", embree " << embree.value << " ± "
        << embree.standardError;
}

}  // namespace
}  // namespace kdar
