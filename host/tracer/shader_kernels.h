// shader_kernels.h — the shared tracer headers (shaders/tracer/) compiled as C++.
//
// Pure headers are included at namespace scope (kdar::shader); the headers
// that read scene buffers are included inside structs whose members carry the
// buffers under the names the GLSL uses:
//   BvhKernel            — bvh_traverse.h: trBvhClosest / trBvhOccluded (and
//                          alpha.h's trAlphaIgnores, which Embree's filters call)
//   ShadingKernel<T>     — shading.h: trShadeSample, tracing through T::closest /
//                          T::occluded (the shared BVH tracer or Embree)
// Include this header once per translation unit, before anything else that
// includes shaders/rng.h.
#pragma once

#include "cpu_reference/glsl_shim.h"

namespace kdar::shader {
using namespace kdar::glsl;
#include "shaders/rng.h"
#include "shaders/tracer/scene_abi.h"
#include "shaders/tracer/tmath.h"
#include "shaders/tracer/motion.h"
#include "shaders/tracer/ray.h"
#include "shaders/tracer/intersect.h"
#include "shaders/tracer/shape_uv.h"
#include "shaders/tracer/camera.h"
#include "shaders/tracer/envmap.h"
#include "shaders/tracer/bsdf.h"
#include "shaders/tracer/layered.h"

struct BvhKernel {
    GpuSceneInfo kdarInfo{};
    const GpuInstance* kdarInstances = nullptr;
    const GpuBvhNode* kdarNodes = nullptr;
    const GpuTriangle* kdarTriangles = nullptr;
    const float* kdarImages = nullptr;     // alpha masks' textures
    const GpuTexOp* kdarTexOps = nullptr;
#include "shaders/tracer/bvh_traverse.h"
};
// texture.h and alpha.h read buffers, so each kernel struct needs its own
// copy: the ShadingKernel below includes them again (an area light's alpha).
#undef KDAR_TRACER_TEXTURE_H
#undef KDAR_TRACER_NOISE_H
#undef KDAR_TRACER_ALPHA_H

template <class Tracer>
struct ShadingKernel {
    const Tracer* tracer = nullptr;
    GpuCamera kdarCamera{};
    GpuSceneInfo kdarInfo{};
    const GpuInstance* kdarInstances = nullptr;
    const GpuTriangle* kdarTriangles = nullptr;
    const GpuMaterial* kdarMaterials = nullptr;
    const GpuLight* kdarLights = nullptr;
    const GpuAreaLight* kdarAreaLights = nullptr;
    const float* kdarLightCdf = nullptr;
    const float* kdarImages = nullptr;
    const GpuTexOp* kdarTexOps = nullptr;
    bool traceClosest(TrRay ray, TrHit& hit) const { return tracer->closest(ray, hit); }
    bool traceOccluded(TrRay ray) const { return tracer->occluded(ray); }
#include "shaders/tracer/shading.h"
};

}  // namespace kdar::shader
