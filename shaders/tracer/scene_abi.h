// scene_abi.h — the "scene" section of the GPU data layout (std430), shared by
// GLSL and C++. Only vec4 / uvec4 / float / uint members (and structs/arrays of
// them), so std430 and C++ agree without padding rules; C++ static_asserts the
// sizes. Filled by host/tracer/gpu_scene.cpp, read by shaders/tracer/*.h.
//
// Buffers (names the kernels use; GLSL declares them, C++ kernel structs hold
// pointers of the same names):
//   GpuCamera   kdarCamera;        GpuSceneInfo kdarInfo;     (one header block)
//   GpuInstance kdarInstances[];   one per scene Shape, in Scene::shapes order
//   GpuBvhNode  kdarNodes[];       all instances' BVHs, depth-first, absolute indices
//   GpuTriangle kdarTriangles[];   object space, each instance's in BVH-leaf order
//   GpuMaterial kdarMaterials[];   GpuLight kdarLights[];
//   GpuAreaLight kdarAreaLights[]; float kdarLightCdf[];  (triangle area CDFs)
//   GpuTexOp kdarTexOps[];         texture programs (GpuMaterial::tex)
//   float kdarImages[];            the meshes' shading normals (object space, 3 floats a
//                                  vertex, at GpuTriangle::id.yzw); environment maps of
//                                  TR_LIGHT_IMAGE lights, each at
//                                  GpuLight::kind.y, N = kind.z texels a side:
//                                  [0, 9) world→light rows, [9, 18) light→world rows,
//                                  then N²·3 radiance texels (scale applied, row-major,
//                                  row = v·N), N² texel densities over the square
//                                  (N²·f/Σf, f the channel mean), N row CDFs (the
//                                  marginal), N² column CDFs (one row of N per row),
//                                  with a portal (GpuLight::vec.w 1) 16 floats more:
//                                  its corner, edges e1, e2, their duals f1, f2
//                                  (3 floats each, world space) and its area;
//                                  then the image textures' rgb texels (GpuTexOp::image);
//                                  each TR_LIGHT_SPOT light's 14 floats at GpuLight::kind.y:
//                                  [0, 9) world→light rows (the CTM's inverse linear part),
//                                  [9, 12) its axis in light space, 12 cos falloff end,
//                                  13 cos falloff start;
//                                  each TR_LIGHT_GONIOMETRIC light's at kind.y: [0, 9) world→light
//                                  rows (pbrt's y/z swap included), then N² intensities (N = kind.z,
//                                  rows top first); each TR_LIGHT_PROJECTION light's at kind.y:
//                                  [0, 9) world→light rows (pbrt's y flip included), 9 1/tan(fov/2),
//                                  10, 11 the screen's half width and height, then rgb texels of
//                                  kind.z × kind.w (rows top first);
//                                  a realistic camera's interfaces and exit pupil bounds
//                                  (GpuCamera::lensSystem, lens.h)
#ifndef KDAR_TRACER_SCENE_ABI_H
#define KDAR_TRACER_SCENE_ABI_H
#include "../prelude.h"

#define TR_NONE 0xFFFFFFFFu
#define TR_SHAPE_TRIANGLES 0u
#define TR_SHAPE_SPHERE 1u    // boundsLo.w radius, boundsHi.w phimax in turns, geom.z/w the bits of zmin/zmax (±radius: whole)
#define TR_SHAPE_CYLINDER 2u  // boundsLo.w radius, boundsHi.w phimax in turns, geom.z/w the bits of zmin/zmax
#define TR_SHAPE_DISK 3u      // boundsLo.w radius, boundsHi.w phimax in turns, geom.z/w the bits of height/innerradius
#define TR_MAT_DIFFUSE 0u
#define TR_MAT_CONDUCTOR 1u
#define TR_MAT_COATED 2u
#define TR_MAT_DIELECTRIC 3u
#define TR_MAT_DIFFUSE_TRANSMISSION 4u
#define TR_MAT_MIX 5u  // kind.z, kind.w: the two materials; diffuse.x: the second's probability
#define TR_MAT_THIN_DIELECTRIC 7u   // a thin slab of index eta.x: specular only (kind.y = 1)
#define TR_MAT_COATED_CONDUCTOR 6u  // coat: specular.w alpha, eta.w index; base: eta/k rgb, diffuse.w alpha
// Roughness alphas (scene.h kMinRoughnessAlpha, kSmoothRoughnessAlpha): the
// microfacet lobe's narrowest, and below which a lobe is a delta (pbrt's
// "effectively smooth"; a layer's smooth interface is alpha 0).
#define TR_MIN_ALPHA 1.0e-3f
#define TR_SMOOTH_ALPHA 1.0e-3f
#define TR_TEX_CONSTANT 0u      // value
#define TR_TEX_IMAGE 1u         // bilinear lookup in kdarTexels (texture.h)
#define TR_TEX_CHECKERBOARD 2u  // operands y (even squares), z (odd)
#define TR_TEX_SCALE 3u         // operands y × z
#define TR_TEX_MIX 4u           // operands y·(1 − a) + z·a, a = operand w's first channel
#define TR_TEX_SQRT 5u          // sqrt(max(operand y, 0)): pbrt's RoughnessToAlpha
#define TR_TEX_DIRECTION_MIX 6u // operands y·|n·dir| + z·(1 − |n·dir|), dir = planeS.xyz (unit, world)
#define TR_TEX_DOTS 7u          // operands y (outside the dots), z (inside); image.x the noise table
#define TR_TEX_FBM 8u           // pbrt's FBm at the texture-space point: value.x ω, mapping.y octaves,
#define TR_TEX_WRINKLED 9u      // Turbulence alike; windy: none (image.x the noise table: noise.h)
#define TR_TEX_WINDY 10u
#define TR_TEX_MARBLE 11u       // pbrt's marble: value.x ω, y scale, z variation, mapping.y octaves
// GpuTexOp::mapping.x: how image, checkerboard and dots ops find (s, t) (texture.h).
#define TR_TEX_MAP_UV 0u           // (map.x·u + map.z, map.y·v + map.w)
#define TR_TEX_MAP_SPHERICAL 1u    // of the texture-space point (toTexX..Z)
#define TR_TEX_MAP_CYLINDRICAL 2u
#define TR_TEX_MAP_PLANAR 3u       // (map.z + q·planeS, map.w + q·planeT)
#define TR_TEX_MAP_3D 4u           // a 3D checkerboard: the texture-space point itself
#define TR_TEX_WRAP_REPEAT 0u
#define TR_TEX_WRAP_BLACK 1u
#define TR_TEX_WRAP_CLAMP 2u
#define TR_TEX_REGISTERS 8u     // the most ops in one texture program (the host refuses more)
#define TR_LIGHT_POINT 0u
#define TR_LIGHT_DISTANT 1u
#define TR_LIGHT_INFINITE 2u
#define TR_LIGHT_IMAGE 3u  // equal-area environment map in kdarImages (envmap.h, shading.h)
#define TR_LIGHT_SPOT 4u   // a point light with pbrt-v4's smoothstep cone (shading.h trSpotFalloff)
#define TR_LIGHT_GONIOMETRIC 5u  // a point light times an equal-area image of directions (trGoniometricIntensity)
#define TR_LIGHT_PROJECTION 6u   // a point light projecting an image through a pinhole (trProjectionIntensity)
#define TR_BVH_STACK 64
#define TR_INF_T 3.0e38f
#define TR_PI 3.14159265358979f
#define TR_INV_PI 0.318309886183791f

// Motion of an instance or the camera (scene.h's rule): T and S lerp, R nlerp.
// Animated: t0/q0/s0 at times.x, t1/q1/s1 at times.y; q1 already sign-fixed to
// the shortest arc on the host. Static (times.w == 0): fwd/inv are used as is.
struct GpuMotion {
    vec4 t0;     // translation at start (w unused)
    vec4 q0;     // rotation quaternion (x, y, z, w) at start
    vec4 s0[3];  // rows of the 3×3 scale matrix at start (w unused)
    vec4 t1;
    vec4 q1;
    vec4 s1[3];
    vec4 fwd[3]; // static only: rows of object→world [A | T]
    vec4 inv[3]; // static only: rows of world→object
    vec4 times;  // x start time, y end time, z 1/(end-start) (0 if equal), w 1 = animated
};

struct GpuInstance {
    GpuMotion motion;
    vec4 boundsLo;  // world-space bound over the whole motion; w: sphere, cylinder or disk radius
    vec4 boundsHi;  // w: cylinder or disk phimax in turns (0, 1]
    vec4 emission;  // rgb: area-light radiance L; w: 1 = two-sided
    uvec4 geom;     // x kind (TR_SHAPE_*), y root node (TR_NONE: empty), z first triangle, w triangle count
                    // (sphere, cylinder: z, w floatBitsToUint of zmin, zmax; disk: of height, innerradius)
    uvec4 shade;    // x material, y area-light index or TR_NONE, z reverseOrientation, w the alpha
                    // mask's texture program (alpha.h): first op << 4 | op count (0: none)
};
#define TR_ALPHA_FIRST(w) ((w) >> 4u)
#define TR_ALPHA_COUNT(w) ((w) & 15u)

// Depth-first: an inner node's left child is the next node, its right child is meta.x.
struct GpuBvhNode {
    vec4 lo;     // object-space box (slightly padded), w unused
    vec4 hi;
    uvec4 meta;  // inner: x right child, y 0, z split axis; leaf: x first triangle, y count (>0)
};

struct GpuTriangle {
    vec4 p0;   // object space vertex 0
    vec4 e1;   // p1 - p0
    vec4 e2;   // p2 - p0
    uvec4 id;  // x: index of the triangle in its Shape's mesh; y, z, w: the shading
               // normals of vertices 0, 1, 2 in kdarImages (TR_NONE: none)
    vec4 uv01; // texture coordinates of vertices 0 (xy) and 1 (zw)
    vec4 uv2;  // of vertex 2 (xy); zw unused
};

struct GpuMaterial {
    vec4 diffuse;   // rgb reflectance (diffuse transmission: R); mix: x the amount; w: coated conductor's base alpha
    vec4 specular;  // rgb F0 (Schlick; diffuse transmission: T), w: GGX alpha (clamped on the host)
    uvec4 kind;     // x: TR_MAT_*, y: 1 = specular (delta) lobe; mix: z, w the two materials
    vec4 eta;       // conductor: rgb real part of the complex index; dielectric: x the index; w: a coat's index
    vec4 k;         // conductor: rgb imaginary part (absorption)
    uvec4 tex;      // texture programs (kdarTexOps): x first op, y op count (0: none) of the
                    // reflectance (diffuse.rgb; a conductor's: its index, shading.h); z, w of the
                    // transmittance (specular.rgb)
    uvec4 tex2;     // x, y: of the roughness alpha (specular.w, pbrt's remap folded in; a mix: its
                    // amount, diffuse.x); z, w: of a coated conductor's base alpha (diffuse.w)
    vec4 medium;    // layered: rgb the albedo of the medium between the layers (0: none), w its
                    // Henyey–Greenstein asymmetry g in [−0.99, 0.99]
    uvec4 tex3;     // x, y: the displacement's texture program (bump mapping); z, w: the
                    // normal map's (shading.h trPerturbedNormal; 0 ops: none)
    uvec4 tex4;     // x, y: a coated material's thickness program (k.w at each hit); z, w: a
                    // conductor's or dielectric's vroughness alpha (aniso.w at each hit, with
                    // tex2.xy u's: the anisotropic lobe of a textured pair)
    vec4 aniso;     // conductor, dielectric: w the GGX alpha along n × tangent where it differs from
                    // specular.w's (anisotropic; 0: isotropic); xyz the hit's unit shading tangent, along
                    // which specular.w applies (0 in the buffer: the shading loop fills it in, bsdf.h)
    vec4 coatEta;   // layered: xyz the coat's index at 630/532/465 nm (eta.w: the one in use; unequal:
                    // dispersive, shading.h); w unused
};

// One op of a texture program: ops first .. first + count − 1 of a material's
// texture write registers 0 .. count − 1; operands name earlier registers; the
// last register is the texture's value (texture.h).
struct GpuTexOp {
    uvec4 op;     // x: TR_TEX_*, y, z, w: operand registers
    vec4 value;   // constant: rgb; image: x the scale, y 1 = invert (1 − v), z 1 = a float image (no clamp at 0)
    vec4 map;     // image, checkerboard, dots: the uv mapping (s, t) = (x·u + z, y·v + w); planar: z, w the deltas
    uvec4 image;  // image: x first float in kdarImages (rgb texels, rows top first), y width, z height, w wrap;
                  // dots, fbm, wrinkled, windy: x first of the 256 floats of Perlin's permutation
    vec4 toTexX;  // texture space ← world: rows of an affine map (spherical, cylindrical, planar, 3D)
    vec4 toTexY;
    vec4 toTexZ;
    vec4 planeS;  // planar: xyz v1 (s); directionmix: xyz the unit direction
    vec4 planeT;  // planar: xyz v2 (t)
    uvec4 mapping;  // x: TR_TEX_MAP_*; y: fbm, wrinkled: octaves
};

struct GpuLight {
    vec4 radiance;  // rgb: I (point) or L (distant, infinite); image: the map's mean
    vec4 vec;       // point, spot: world position; distant: unit direction TOWARD the light;
                    // image: w 1 with a portal, xyz its unit normal (light only through it, from dir · xyz > 0)
    uvec4 kind;     // x: TR_LIGHT_*; image: y offset in kdarImages, z N, w 1 if the map is black
};

struct GpuAreaLight {
    uvec4 info;  // x instance, y first kdarLightCdf entry, z triangle count (0: sphere, cylinder, disk), w unused
};

// GpuCamera::shutter.w: the projection (camera.h).
#define TR_CAMERA_PERSPECTIVE 0.0f
#define TR_CAMERA_ORTHOGRAPHIC 1.0f
#define TR_CAMERA_SPHERICAL_EQUAL_AREA 2.0f
#define TR_CAMERA_SPHERICAL_EQUIRECT 3.0f
#define TR_CAMERA_REALISTIC 4.0f  // a lens system (lens.h): GpuCamera::realistic, lensSystem

struct GpuCamera {
    GpuMotion motion;  // camera → world
    vec4 lens;         // x tangent of half the fov (orthographic: 1), y screen half-width, z screen half-height, w lens radius
    vec4 shutter;      // x focal distance, y shutter open, z shutter close, w the projection (camera.h: 0 perspective,
                       // 1 orthographic, 2 spherical equal-area, 3 spherical equirectangular)
    vec4 film;         // x width, y height (pixels of the rendered image); z, w the screen window's centre (pbrt's screenwindow; 0: centred)
    vec4 crop;         // the rendered image's window of the whole film (pbrt's cropwindow), in
                       // [0, 1]: x, y its top left corner, z, w its size; (0, 0, 1, 1): all of it
    vec4 realistic;    // realistic: x, y the film's physical width and height (m), z half its
                       // diagonal, w the rear element's distance from the film
    uvec4 lensSystem;  // realistic: x first float of the interfaces in kdarImages (4 each, front to
                       // rear), y their count, z first float of the exit pupil bounds (4 each), w their count
};

struct GpuSceneInfo {
    uvec4 counts;  // x instances, y lights, z area lights, w seed
    vec4 env;      // rgb: summed radiance of the infinite lights, w: 1 if any
    vec4 scale;    // x: min(1, the scene's extent), the absolute part of shadow-ray offsets;
                   // y: pbrt's maxcomponentvalue (0: no clamp); zw unused
    uvec4 path;    // x: most path vertices shaded (pbrt's maxdepth; 1 = direct lighting, 0 = emission only); yzw unused
};

#ifdef __cplusplus
static_assert(sizeof(GpuMotion) == 17 * 16, "GpuMotion std430 size");
static_assert(sizeof(GpuInstance) == 22 * 16, "GpuInstance std430 size");
static_assert(sizeof(GpuBvhNode) == 48, "GpuBvhNode std430 size");
static_assert(sizeof(GpuTriangle) == 96, "GpuTriangle std430 size");
static_assert(sizeof(GpuMaterial) == 192, "GpuMaterial std430 size");
static_assert(sizeof(GpuTexOp) == 160, "GpuTexOp std430 size");
static_assert(sizeof(GpuLight) == 48, "GpuLight std430 size");
static_assert(sizeof(GpuAreaLight) == 16, "GpuAreaLight std430 size");
static_assert(sizeof(GpuCamera) == 23 * 16, "GpuCamera std430 size");
static_assert(sizeof(GpuSceneInfo) == 64, "GpuSceneInfo std430 size");
#endif

#endif
