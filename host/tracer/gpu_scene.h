// gpu_scene.h — a Scene flattened into the std430 buffers of scene_abi.h: the
// data both tracers and the shading code read (the Vulkan path uploads the same
// vectors). One GpuInstance per Scene::shapes entry, in order.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "kdar/render_space.h"
#include "scene/scene.h"
#include "tracer/shader_kernels.h"

namespace kdar {

struct GpuScene {
    shader::GpuCamera camera{};
    shader::GpuSceneInfo info{};
    std::vector<shader::GpuInstance> instances;
    std::vector<shader::GpuBvhNode> nodes;
    std::vector<shader::GpuTriangle> triangles;
    std::vector<shader::GpuMaterial> materials;
    std::vector<shader::GpuLight> lights;
    std::vector<shader::GpuAreaLight> areaLights;
    std::vector<float> lightCdf;
    // The meshes' shading normals, the image infinite lights' maps and
    // tables, then the image textures' texels (scene_abi.h, kdarImages).
    std::vector<float> images;
    std::vector<shader::GpuTexOp> texOps;  // texture programs (GpuMaterial::tex)
    // Host only: kdarTriangles index of triangle k of instance i is
    // triangleSlot[instances[i].geom.z + k] (Embree reports mesh indices).
    std::vector<std::uint32_t> triangleSlot;
    float timeMin = 0.0f, timeMax = 0.0f;  // union of the shutter and all motion intervals
    // Index in a render-space sample of x, y, t, u, v, ls, lt (Dim order); -1: absent.
    std::array<int, 7> dimIndex{};
    int D = 2;
};

// Reads and checks every image infinite light's map (the errors buildGpuScene
// would give), for `kdar info`.
void checkEnvironmentMaps(const Scene& scene);

// The motion rule's upload form of an animated transform (scene.h).
shader::GpuMotion toGpuMotion(const AnimatedTransform& at);

// Throws kdar::Error on a bad material index or a BVH too deep to traverse.
GpuScene buildGpuScene(const Scene& scene, const RenderSpace& space, int width, int height,
                       std::uint32_t seed = 0);

}  // namespace kdar
