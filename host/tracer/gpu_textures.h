// gpu_textures.h — Scene::textures flattened into the texture programs of
// scene_abi.h (GpuTexOp, kdarTexOps) and their images' texels (kdarTexels),
// the form shaders/tracer/texture.h evaluates.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "scene/scene.h"
#include "tracer/shader_kernels.h"

namespace kdar {

class TextureProgramBuilder {
public:
    explicit TextureProgramBuilder(const Scene& scene) : scene_(scene) {}

    // The program of texture t (first op, op count), built once per texture;
    // each image is read and stored once however many programs use it.
    // Throws kdar::Error for an unreadable image or a program beyond
    // kMaxTextureOps ops (`user` names who asked, for the message).
    glm::uvec2 program(int t, const std::string& user);

    std::vector<shader::GpuTexOp> ops;
    std::vector<float> texels;

private:
    std::uint32_t emit(int t, std::vector<shader::GpuTexOp>& prog);
    // Where Perlin's permutation lies in texels (appended on first use).
    std::uint32_t noiseTable();

    const Scene& scene_;
    std::map<int, glm::uvec2> programs_;
    std::map<int, glm::uvec3> images_;  // image texture → (first texel float, width, height)
    std::optional<std::uint32_t> noiseTable_;
};

// Whether op's image.x is an offset into the builder's texels (an image's
// texels, Perlin's permutation), which moves with them into kdarImages.
bool readsTexels(const shader::GpuTexOp& op);

// Reads every image texture (the errors buildGpuScene would give), for `kdar info`.
void checkTextureImages(const Scene& scene);

}  // namespace kdar
