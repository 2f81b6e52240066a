// trace_check.comp — the trace kernel: the scene integrand on the GPU, one
// render-space sample per invocation through the shared BVH tracer and the
// shared shading code (shaders/tracer/). Run by host/vk_trace/
// (VulkanTracePath); its C++ twin is the same headers in host/tracer/
// (shader_kernels.h, TracerKind::Shared), and `kdar crosscheck` compares the
// two bitwise (docs/vulkan.md, "Trace kernel").
// Invocation i reads samples[i*D .. i*D+D-1] and writes results[i*8 .. i*8+7] =
// (r, g, b, depth, velocity x, velocity y, loop-limit flag, 0): no sharing between
// invocations, no subgroup operations, so the work group size (64) assumes no
// subgroup width. The name stays "trace_check" (host/tracer/shared_tracer.h and
// docs/tracers.md refer to it).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "tracer/scene_abi.h"

layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) readonly buffer SceneHeader { GpuCamera kdarCamera; GpuSceneInfo kdarInfo; };
layout(std430, set = 0, binding = 1) readonly buffer Instances { GpuInstance kdarInstances[]; };
layout(std430, set = 0, binding = 2) readonly buffer Nodes { GpuBvhNode kdarNodes[]; };
layout(std430, set = 0, binding = 3) readonly buffer Triangles { GpuTriangle kdarTriangles[]; };
layout(std430, set = 0, binding = 4) readonly buffer Materials { GpuMaterial kdarMaterials[]; };
layout(std430, set = 0, binding = 5) readonly buffer Lights { GpuLight kdarLights[]; };
layout(std430, set = 0, binding = 6) readonly buffer AreaLights { GpuAreaLight kdarAreaLights[]; };
layout(std430, set = 0, binding = 7) readonly buffer LightCdf { float kdarLightCdf[]; };
layout(std430, set = 0, binding = 8) readonly buffer Images { float kdarImages[]; };
layout(std430, set = 0, binding = 9) readonly buffer TexOps { GpuTexOp kdarTexOps[]; };
layout(std430, set = 0, binding = 10) readonly buffer Samples { float samples[]; };
layout(std430, set = 0, binding = 11) writeonly buffer Results { float results[]; };
// dimsA = index in a sample of (x, y, t, u), dimsB = (v, ls, lt, unused); TR_NONE: absent.
layout(push_constant) uniform Push { uvec4 dimsA; uvec4 dimsB; uint count; uint D; } pc;

#include "tracer/bvh_traverse.h"

bool traceClosest(TrRay ray, inout TrHit hit) { return trBvhClosest(ray, hit); }
bool traceOccluded(TrRay ray) { return trBvhOccluded(ray); }

#include "tracer/shading.h"

float coord(uint base, uint dim) { return dim == TR_NONE ? 0.5f : samples[base + dim]; }

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    uint base = i * pc.D;
    TrSample s;
    s.x = coord(base, pc.dimsA.x);
    s.y = coord(base, pc.dimsA.y);
    s.t = coord(base, pc.dimsA.z);
    s.u = coord(base, pc.dimsA.w);
    s.v = coord(base, pc.dimsB.x);
    s.ls = coord(base, pc.dimsB.y);
    s.lt = coord(base, pc.dimsB.z);
    TrResult r = trShadeSample(s);
    results[i * 8u + 0u] = r.rgb.x;
    results[i * 8u + 1u] = r.rgb.y;
    results[i * 8u + 2u] = r.rgb.z;
    results[i * 8u + 3u] = r.depth;
    results[i * 8u + 4u] = r.velocity.x;
    results[i * 8u + 5u] = r.velocity.y;
    // lavapipe's loop-limit probe (shaders/kdtree/kd_loop_probe.glsl explains
    // it): a loop whose trip count (2) the compiler cannot know; if the driver cut
    // this batch's loops short, slot 6 says so and the host fails the call.
    uint want = 2u + (pc.D >> 8u);
    uint n = 0u;
    for (uint k = 0u; k < want; ++k) n = n + 1u;
    results[i * 8u + 6u] = n == want ? 0.0f : 1.0f;
    results[i * 8u + 7u] = 0.0f;
}
