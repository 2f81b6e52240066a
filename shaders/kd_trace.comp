// kd_trace.comp — the trace kernel: the scene integrand at every valid dart slot,
// through the shared BVH tracer and shading (shaders/tracer/). Two callers:
//  - the kd rounds (paper §4: "sampling" of a round; host/vk_kdtree/), whose C++
//    twin is the CPU loop in cpu_reference/kdtree/kd_rounds.cpp calling the
//    Integrand on the same points; values stored with denormals flushed;
//  - VulkanTracePath (host/vk_trace/: stage 1's samples, the random sampler on a
//    device, `kdar crosscheck`'s trace stage), whose C++ twin is the shared
//    tracer itself (TracerKind::Shared): run.w = KD_TRACE_RAW, values as traced.
// One kernel for both, so a device compiles the shading code once (lavapipe:
// about 35 s cold; docs/vulkan.md, "Compile time on lavapipe").
// Invocation i = one dart slot j: j = i (every slot, the invalid ones returning)
// or, with run.w & KD_TRACE_LISTED, j = the dart list's entry i (kd_trace_list.comp,
// dispatched indirectly: only the valid slots). Reads dpos[j] and ddat[j],
// writes dval[j], daux[j] (r, g, b / depth, velocity x, y). An evaluation
// depends on its point only, so slot order, list order and work-group size do
// not matter.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define KD_TRACE_KERNEL  // no Sobol table: the scene buffers take its binding; the dart list sval's (kdtree_abi.h)
#include "kdtree/kd_bindings.glsl"
#include "kdtree/kd_loop_probe.glsl"
#include "tracer/scene_abi.h"

layout(local_size_x_id = 0) in;  // the width is chosen per device (host/vk_kdtree/)
layout(std430, set = 0, binding = KD_B_SCENE + 0) readonly buffer SceneHeader { GpuCamera kdarCamera; GpuSceneInfo kdarInfo; };
layout(std430, set = 0, binding = KD_B_SCENE + 1) readonly buffer Instances { GpuInstance kdarInstances[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 2) readonly buffer Nodes { GpuBvhNode kdarNodes[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 3) readonly buffer Triangles { GpuTriangle kdarTriangles[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 4) readonly buffer Materials { GpuMaterial kdarMaterials[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 5) readonly buffer Lights { GpuLight kdarLights[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 6) readonly buffer AreaLights { GpuAreaLight kdarAreaLights[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 7) readonly buffer LightCdf { float kdarLightCdf[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 8) readonly buffer Images { float kdarImages[]; };
layout(std430, set = 0, binding = KD_B_SCENE + 9) readonly buffer TexOps { GpuTexOp kdarTexOps[]; };
layout(std430, push_constant) uniform KdTracePushBlock { KdTracePush pc; };

#include "tracer/bvh_traverse.h"

bool traceClosest(TrRay ray, inout TrHit hit) { return trBvhClosest(ray, hit); }
bool traceOccluded(TrRay ray) { return trBvhOccluded(ray); }

#include "tracer/shading.h"

float coord(uint base, uint dim) { return dim == TR_NONE ? 0.5f : dpos[base + dim]; }

void main() {
    bool listed = (pc.run.w & KD_TRACE_LISTED) != 0u;
    if (gl_GlobalInvocationID.x >= (listed ? dlist[KD_DLIST_COUNT] : pc.run.x)) return;
    uint j = listed ? dlist[KD_DLIST_HEAD + gl_GlobalInvocationID.x] : gl_GlobalInvocationID.x + pc.run.y;
    uint fl = ddat[j * 4u + 1u];
    if ((fl & KD_D_VALID) == 0u) return;
    uint base = j * KD_MAXD;
    TrSample s;
    s.x = coord(base, pc.dimsA.x);
    s.y = coord(base, pc.dimsA.y);
    s.t = coord(base, pc.dimsA.z);
    s.u = coord(base, pc.dimsA.w);
    s.v = coord(base, pc.dimsB.x);
    s.ls = coord(base, pc.dimsB.y);
    s.lt = coord(base, pc.dimsB.z);
    TrResult r = trShadeSample(s, (pc.run.w & KD_TRACE_NO_MOTION) == 0u);
    // The kd rounds store values as the kd kernels store every outside value
    // (smath.h), like the CPU loop in kd_rounds.cpp: no denormal enters a buffer.
    bool raw = (pc.run.w & KD_TRACE_RAW) != 0u;
    dval[j * 4u + 0u] = raw ? r.rgb.x : kdFlushDenormal(r.rgb.x);
    dval[j * 4u + 1u] = raw ? r.rgb.y : kdFlushDenormal(r.rgb.y);
    dval[j * 4u + 2u] = raw ? r.rgb.z : kdFlushDenormal(r.rgb.z);
    daux[j * 4u + 0u] = raw ? r.depth : kdFlushDenormal(r.depth);
    daux[j * 4u + 1u] = raw ? r.velocity.x : kdFlushDenormal(r.velocity.x);
    daux[j * 4u + 2u] = raw ? r.velocity.y : kdFlushDenormal(r.velocity.y);
    kdCheckLoopLimit(j / pc.run.z, KD_K_TRACE);  // run.z = K (the trace path: its batch, one tree record)
}
