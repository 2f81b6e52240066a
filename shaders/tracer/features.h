// features.h — what a scene uses, so that a device compiles only that.
//
// TR_HAS(TR_F_X) is true where the scene may need feature X. On the CPU it is
// always true: the C++ tracer is the whole integrand, and its branches cost
// nothing where they are not taken. In GLSL it reads kdarSceneFeatures, a
// specialization constant (constant_id 1) that the host sets from the scene
// (host/tracer/trace_features.cpp) when it creates kd_trace's pipeline; the
// compiler then removes the code of every feature left out.
//
// Why: lavapipe executes both sides of every branch for all eight SIMD lanes
// (llvmpipe masks, it does not jump), so each sample paid for every material,
// light kind, texture program, lens system and motion blend the tracer knows,
// used or not (docs/vulkan.md, "Branches on lavapipe"). GPUs gain too: fewer
// registers for the code left.
//
// A guard only ever removes code that the scene cannot reach: every TR_HAS
// stands in a condition that is false wherever the feature is absent, so a
// specialized kernel computes the same bits as the whole one. `kdar
// crosscheck` (whole C++ integrand against the specialized kernel, bitwise)
// is the proof, per scene.
#ifndef KDAR_TRACER_FEATURES_H
#define KDAR_TRACER_FEATURES_H
#include "../prelude.h"

#define TR_F_TEXTURES 0x1u       // texture programs on materials (kdarTexOps in trShadingMaterial, mixes)
#define TR_F_ALPHA 0x2u          // alpha masks (alpha.h)
#define TR_F_LAYERED 0x4u        // coated diffuse / coated conductor (layered.h)
#define TR_F_BOUNCES 0x8u        // maxdepth > 1: a path goes on after its first vertex
#define TR_F_MIX 0x10u           // mix materials
#define TR_F_DISPERSION 0x20u    // a dielectric or coat whose index differs between channels
#define TR_F_BUMP_ANISO 0x40u    // bump or normal maps, anisotropic lobes (the surface's derivatives)
#define TR_F_SHAPED_LIGHTS 0x80u // spot, goniometric and projection lights
#define TR_F_ENV_IMAGE 0x100u    // image infinite lights (env_light.h)
#define TR_F_AREA_LIGHTS 0x200u  // area lights
#define TR_F_MOTION 0x400u       // an instance or the camera moves during the shutter
#define TR_F_REALISTIC 0x800u    // the realistic camera's lens system (lens.h)
#define TR_F_QUADRICS 0x1000u    // spheres, cylinders, disks
#define TR_F_TRIANGLES 0x2000u   // triangle meshes
#define TR_F_ALL 0x3FFFu

#ifdef __cplusplus
#define TR_HAS(f) true
#else
layout(constant_id = 1) const uint kdarSceneFeatures = TR_F_ALL;
#define TR_HAS(f) ((kdarSceneFeatures & (f)) != 0u)
#endif

#endif
