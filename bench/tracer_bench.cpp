// tracer_bench.cpp — closest-hit rays per second of the shared BVH tracer and
// Embree, single thread, the same rays: incoherent (random origins/directions)
// and coherent (pinhole camera rays in raster order), on a static and a moving
// synthetic scene of several thousand triangles. Run by hand:
//   build/kdar_tracer_bench [triangles=6000] [rays=400000]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "tracer/embree_tracer.h"
#include "tracer/gpu_scene.h"
#include "tracer/shared_tracer.h"
#include "tracer/synthetic_scene.h"

using namespace kdar;

template <class T>
double raysPerSecond(const T& tracer, const std::vector<shader::TrRay>& rays, int& hits) {
    hits = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (const shader::TrRay& r : rays) {
        shader::TrHit h;
        hits += tracer.closest(r, h);
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return double(rays.size()) / s;
}

int main(int argc, char** argv) {
    int triangles = argc > 1 ? std::atoi(argv[1]) : 6000;
    int count = argc > 2 ? std::atoi(argv[2]) : 400000;
    for (bool moving : {false, true}) {
        SyntheticSceneOptions o;
        o.triangles = triangles;
        o.meshes = 8;
        o.spheres = 32;
        o.moving = moving;
        Scene scene = makeSyntheticScene(o);
        GpuScene gpu = buildGpuScene(scene, makeRenderSpace(moving, false, true), 640, 640);
        SharedTracer shared(gpu);
        EmbreeTracer embree(scene, gpu);
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> U(-1.0f, 1.0f);
        std::normal_distribution<float> N(0.0f, 1.0f);
        std::vector<shader::TrRay> incoherent(count), coherent(count);
        for (shader::TrRay& r : incoherent) {
            r.o = glm::vec3(6.0f * U(rng), 6.0f * U(rng), 6.0f * U(rng));
            r.d = glm::normalize(glm::vec3(N(rng), N(rng), N(rng)));
            r.tmin = 0.0f;
            r.tmax = TR_INF_T;
            r.time = 0.5f + 0.5f * U(rng);
        }
        int side = 1;
        while (side * side < count) ++side;
        for (int i = 0; i < count; ++i) {
            glm::vec3 dc;
            float sx = (float(i % side) + 0.5f) / side, sy = (float(i / side) + 0.5f) / side;
            coherent[i] = shader::trCameraRay(gpu.camera, sx, sy, 0.5f, 0.5f, 0.5f + 0.5f * U(rng), dc);
        }
        std::printf("%s scene: %d triangles in %d meshes + %d spheres, %zu BVH nodes\n", moving ? "moving" : "static",
                    triangles, o.meshes, o.spheres, gpu.nodes.size());
        for (int pass = 0; pass < 2; ++pass) {
            const auto& rays = pass == 0 ? incoherent : coherent;
            int hs = 0, he = 0;
            (void)raysPerSecond(shared, rays, hs);  // warm caches
            double s = raysPerSecond(shared, rays, hs);
            double e = raysPerSecond(embree, rays, he);
            std::printf("  %-10s shared %6.2f Mrays/s  embree %6.2f Mrays/s  (hits %d / %d)\n",
                        pass == 0 ? "incoherent" : "coherent", s * 1e-6, e * 1e-6, hs, he);
        }
    }
    return 0;
}
