// kd_trace.comp — evaluates the darts of one round: the scene integrand at every
// valid dart slot (paper §4: "sampling" of a round), through the same
// shared tracer and shading as trace_check.comp. C++ twin: the CPU loop in
// cpu_reference/kdtree/kd_rounds.cpp calls the Integrand (shared tracer in the
// crosscheck) on the same points; test: the crosscheck tests.
// Invocation j = one dart slot: reads dpos[j] and ddat[j], writes dval[j], daux[j]
// (r, g, b / depth, velocity x, y; denormals flushed). An evaluation depends on its point only, so
// slot order and work-group size do not matter.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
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
    if (gl_GlobalInvocationID.x >= pc.run.x) return;
    uint j = gl_GlobalInvocationID.x + pc.run.y;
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
    TrResult r = trShadeSample(s);
    // Stored as the kd kernels store every outside value (smath.h), like the
    // CPU loop in kd_rounds.cpp: no denormal enters a buffer.
    dval[j * 4u + 0u] = kdFlushDenormal(r.rgb.x);
    dval[j * 4u + 1u] = kdFlushDenormal(r.rgb.y);
    dval[j * 4u + 2u] = kdFlushDenormal(r.rgb.z);
    daux[j * 4u + 0u] = kdFlushDenormal(r.depth);
    daux[j * 4u + 1u] = kdFlushDenormal(r.velocity.x);
    daux[j * 4u + 2u] = kdFlushDenormal(r.velocity.y);
    kdCheckLoopLimit(j / pc.run.z, KD_K_TRACE);  // run.z = K
}
