// tracer_compare_test.cpp — the shared BVH tracer against Embree on 100k+
// random rays (random origins, directions and times), static and moving scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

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
    // Embree samples our nlerp rule at 33 steps: not exact, so only most rays agree.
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

}  // namespace
}  // namespace kdar
