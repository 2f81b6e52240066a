// gpu_textures.cpp — see gpu_textures.h.
#include "tracer/gpu_textures.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "kdar/error.h"
#include "tracer/perlin.h"
#include "tracer/texture_images.h"

namespace kdar {

static_assert(kMaxTextureOps == int(TR_TEX_REGISTERS), "scene.h's limit is texture.h's register count");
static_assert(kMaxNoiseOctaves == int(TR_NOISE_MAX_OCTAVES), "scene.h's limit is noise.h's");

namespace {
// No denormal reaches the devices (one may flush it, the other not).
float noDenormal(float v) { return std::fabs(v) < std::numeric_limits<float>::min() ? 0.0f : v; }
glm::vec4 noDenormal(glm::vec4 v) { return {noDenormal(v.x), noDenormal(v.y), noDenormal(v.z), noDenormal(v.w)}; }
}  // namespace

std::uint32_t TextureProgramBuilder::emit(int t, std::vector<shader::GpuTexOp>& prog) {
    const Texture& x = scene_.textures.at(size_t(t));
    std::uint32_t reg[3] = {0u, 0u, 0u};
    const int operands[3] = {x.a, x.b, x.amount};
    for (int k = 0; k < 3; ++k)
        if (operands[k] >= 0) reg[k] = emit(operands[k], prog);
    shader::GpuTexOp op{};
    op.map = glm::vec4(x.su, x.sv, x.du, x.dv);
    // Texture space ← world: the rows of the affine part (glm is column-major).
    const glm::mat4& m = x.textureFromWorld;
    op.toTexX = glm::vec4(m[0][0], m[1][0], m[2][0], m[3][0]);
    op.toTexY = glm::vec4(m[0][1], m[1][1], m[2][1], m[3][1]);
    op.toTexZ = glm::vec4(m[0][2], m[1][2], m[2][2], m[3][2]);
    op.planeS = glm::vec4(x.kind == TextureKind::DirectionMix ? x.direction : x.v1, 0.0f);
    op.planeT = glm::vec4(x.v2, 0.0f);
    switch (x.mapping) {
        case TextureMapping::UV: op.mapping.x = TR_TEX_MAP_UV; break;
        case TextureMapping::Spherical: op.mapping.x = TR_TEX_MAP_SPHERICAL; break;
        case TextureMapping::Cylindrical: op.mapping.x = TR_TEX_MAP_CYLINDRICAL; break;
        case TextureMapping::Planar: op.mapping.x = TR_TEX_MAP_PLANAR; break;
        case TextureMapping::Point3D: op.mapping.x = TR_TEX_MAP_3D; break;
    }
    op.mapping.y = std::uint32_t(x.octaves);
    switch (x.kind) {
        case TextureKind::Constant:
            op.op = glm::uvec4(TR_TEX_CONSTANT, 0u, 0u, 0u);
            op.value = glm::vec4(x.value, 0.0f);
            break;
        case TextureKind::Image: {
            auto it = images_.find(t);
            if (it == images_.end()) {
                const TextureImage img = readTextureImage(x);
                if (texels.size() + img.rgb.size() > size_t(UINT32_MAX))
                    throw Error(x.where + ": Texture \"" + x.name + "\": the scene's textures exceed 2^32 floats");
                const glm::uvec3 place(std::uint32_t(texels.size()), std::uint32_t(img.width), std::uint32_t(img.height));
                texels.insert(texels.end(), img.rgb.begin(), img.rgb.end());
                it = images_.emplace(t, place).first;
            }
            const std::uint32_t wrap = x.wrap == TextureWrap::Repeat  ? TR_TEX_WRAP_REPEAT
                                       : x.wrap == TextureWrap::Black ? TR_TEX_WRAP_BLACK
                                                                      : TR_TEX_WRAP_CLAMP;
            op.op = glm::uvec4(TR_TEX_IMAGE, 0u, 0u, 0u);
            // z: keep values below 0 (a float image, as pbrt's FloatImageTexture; a
            // normal map, which pbrt's Image::Bilerp reads unclamped).
            op.value = glm::vec4(x.scale, x.invert ? 1.0f : 0.0f, x.isFloat || x.normalMap ? 1.0f : 0.0f, 0.0f);
            op.image = glm::uvec4(it->second, wrap);
            break;
        }
        case TextureKind::Checkerboard: op.op = glm::uvec4(TR_TEX_CHECKERBOARD, reg[0], reg[1], 0u); break;
        case TextureKind::Scale: op.op = glm::uvec4(TR_TEX_SCALE, reg[0], reg[1], 0u); break;
        case TextureKind::Mix: op.op = glm::uvec4(TR_TEX_MIX, reg[0], reg[1], reg[2]); break;
        case TextureKind::Sqrt: op.op = glm::uvec4(TR_TEX_SQRT, reg[0], 0u, 0u); break;
        case TextureKind::Pending:  // resolved when parsing ends (pbrt_textures.cpp)
            throw Error(x.where + ": texture \"" + x.name + "\" was never resolved (an internal error)");
        case TextureKind::DirectionMix: op.op = glm::uvec4(TR_TEX_DIRECTION_MIX, reg[0], reg[1], 0u); break;
        case TextureKind::Dots:
            op.op = glm::uvec4(TR_TEX_DOTS, reg[0], reg[1], 0u);
            op.image.x = noiseTable();
            break;
        case TextureKind::Marble:
            op.op = glm::uvec4(TR_TEX_MARBLE, 0u, 0u, 0u);
            op.value = glm::vec4(x.omega, x.marbleScale, x.variation, 0.0f);
            op.image.x = noiseTable();
            break;
        case TextureKind::FBm:
        case TextureKind::Wrinkled:
        case TextureKind::Windy:
            op.op = glm::uvec4(x.kind == TextureKind::FBm        ? TR_TEX_FBM
                               : x.kind == TextureKind::Wrinkled ? TR_TEX_WRINKLED
                                                                 : TR_TEX_WINDY,
                               0u, 0u, 0u);
            op.value = glm::vec4(x.omega, 0.0f, 0.0f, 0.0f);
            op.image.x = noiseTable();
            break;
    }
    op.value = noDenormal(op.value);
    op.map = noDenormal(op.map);
    op.toTexX = noDenormal(op.toTexX);
    op.toTexY = noDenormal(op.toTexY);
    op.toTexZ = noDenormal(op.toTexZ);
    op.planeS = noDenormal(op.planeS);
    op.planeT = noDenormal(op.planeT);
    prog.push_back(op);
    return std::uint32_t(prog.size()) - 1u;
}

bool readsTexels(const shader::GpuTexOp& op) {
    const std::uint32_t k = op.op.x;
    return k == TR_TEX_IMAGE || k == TR_TEX_DOTS || k == TR_TEX_FBM || k == TR_TEX_WRINKLED || k == TR_TEX_WINDY ||
           k == TR_TEX_MARBLE;
}

std::uint32_t TextureProgramBuilder::noiseTable() {
    if (!noiseTable_) {
        noiseTable_ = std::uint32_t(texels.size());
        for (std::uint8_t v : perlinPermutation()) texels.push_back(float(v));
    }
    return *noiseTable_;
}

glm::uvec2 TextureProgramBuilder::program(int t, const std::string& user) {
    auto it = programs_.find(t);
    if (it != programs_.end()) return it->second;
    std::vector<shader::GpuTexOp> prog;
    emit(t, prog);
    if (prog.size() > size_t(kMaxTextureOps))
        throw Error(fmt::format("{}: its texture combines {} textures and values; kdar evaluates at most {}", user,
                                prog.size(), kMaxTextureOps));
    const glm::uvec2 p(std::uint32_t(ops.size()), std::uint32_t(prog.size()));
    ops.insert(ops.end(), prog.begin(), prog.end());
    programs_.emplace(t, p);
    return p;
}

void checkTextureImages(const Scene& scene) {
    for (const Texture& t : scene.textures)
        if (t.kind == TextureKind::Image) (void)readTextureImage(t);
}

}  // namespace kdar
