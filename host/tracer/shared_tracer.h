// shared_tracer.h — the shared BVH tracer (shaders/tracer/bvh_traverse.h) run
// in C++ over a GpuScene: the CPU twin of what kd_trace.comp traverses.
#pragma once

#include "tracer/gpu_scene.h"

namespace kdar {

class SharedTracer {
public:
    // Keeps pointers into `scene`, which must outlive the tracer.
    explicit SharedTracer(const GpuScene& scene) {
        k_.kdarInfo = scene.info;
        k_.kdarInstances = scene.instances.data();
        k_.kdarNodes = scene.nodes.data();
        k_.kdarTriangles = scene.triangles.data();
        k_.kdarImages = scene.images.data();
        k_.kdarTexOps = scene.texOps.data();
    }
    // Closest hit in (tmin, tmax); false (hit.inst == TR_NONE) for a miss.
    bool closest(const shader::TrRay& ray, shader::TrHit& hit) const { return k_.trBvhClosest(ray, hit); }
    // Any hit in (tmin, tmax).
    bool occluded(const shader::TrRay& ray) const { return k_.trBvhOccluded(ray); }
    // Whether instance inst's alpha mask ignores a hit of `worldRay` (alpha.h):
    // triangle tri at barycentrics (b1, b2), or (tri = TR_NONE) the object-space point po.
    bool alphaIgnores(std::uint32_t inst, std::uint32_t tri, float b1, float b2, const glm::vec3& po,
                      const shader::TrRay& worldRay) const {
        return k_.trAlphaIgnores(inst, tri, b1, b2, po, worldRay);
    }

private:
    // The kernel's functions only read their members; mutable because the
    // shared header's functions are not const-qualified.
    mutable shader::BvhKernel k_;
};

}  // namespace kdar
