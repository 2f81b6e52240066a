// scene_integrand.cpp — see scene_integrand.h.
#include "tracer/scene_integrand.h"

#include "tracer/embree_tracer.h"
#include "tracer/gpu_scene.h"
#include "tracer/shared_tracer.h"

namespace kdar {
namespace {

template <class Tracer>
class SceneIntegrand final : public Integrand {
public:
    SceneIntegrand(const Scene& scene, const RenderSpace& space, int width, int height, std::uint32_t seed)
        : space_(space), gpu_(buildGpuScene(scene, space, width, height, seed)) {
        if constexpr (std::is_same_v<Tracer, EmbreeTracer>) tracer_ = std::make_unique<Tracer>(scene, gpu_);
        else tracer_ = std::make_unique<Tracer>(gpu_);
    }
    const RenderSpace& space() const override { return space_; }

    void evaluate(const float* points, std::size_t count, SampleValue* out) const override {
        shade(points, count, out, true);
    }
    void evaluateRadiance(const float* points, std::size_t count, SampleValue* out) const override {
        shade(points, count, out, false);
    }

private:
    void shade(const float* points, std::size_t count, SampleValue* out, bool motion) const {
        shader::ShadingKernel<Tracer> k;
        k.tracer = tracer_.get();
        k.kdarCamera = gpu_.camera;
        k.kdarInfo = gpu_.info;
        k.kdarInstances = gpu_.instances.data();
        k.kdarTriangles = gpu_.triangles.data();
        k.kdarMaterials = gpu_.materials.data();
        k.kdarLights = gpu_.lights.data();
        k.kdarAreaLights = gpu_.areaLights.data();
        k.kdarLightCdf = gpu_.lightCdf.data();
        k.kdarImages = gpu_.images.data();
        k.kdarTexOps = gpu_.texOps.data();
        const int D = gpu_.D;
        for (std::size_t i = 0; i < count; ++i) {
            const float* p = points + i * std::size_t(D);
            auto coord = [&](int dim) { return gpu_.dimIndex[dim] >= 0 ? p[gpu_.dimIndex[dim]] : 0.5f; };
            shader::TrSample s;
            s.x = coord(0);
            s.y = coord(1);
            s.t = coord(2);
            s.u = coord(3);
            s.v = coord(4);
            s.ls = coord(5);
            s.lt = coord(6);
            shader::TrResult r = k.trShadeSample(s, motion);
            out[i].rgb[0] = r.rgb.x;
            out[i].rgb[1] = r.rgb.y;
            out[i].rgb[2] = r.rgb.z;
            out[i].depth = r.depth;
            out[i].velocity[0] = r.velocity.x;
            out[i].velocity[1] = r.velocity.y;
        }
    }

    RenderSpace space_;
    GpuScene gpu_;
    std::unique_ptr<Tracer> tracer_;
};

}  // namespace

std::unique_ptr<Integrand> makeSceneIntegrand(const Scene& scene, const RenderSpace& space, TracerKind kind,
                                              int width, int height, std::uint32_t seed) {
    if (kind == TracerKind::Embree)
        return std::make_unique<SceneIntegrand<EmbreeTracer>>(scene, space, width, height, seed);
    return std::make_unique<SceneIntegrand<SharedTracer>>(scene, space, width, height, seed);
}

}  // namespace kdar
