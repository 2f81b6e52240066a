// scene_buffers.cpp — see scene_buffers.h.
#include "vk_trace/scene_buffers.h"

#include <algorithm>

#include <fmt/format.h>

#include "kdar/error.h"
#include "tracer/gpu_scene.h"
#include "vk/context.h"
#include "vk/kernel.h"

namespace kdar {

namespace {
std::string mib(std::uint64_t bytes) { return fmt::format("{:.1f} MiB ({} bytes)", bytes / 1048576.0, bytes); }
}  // namespace

SceneBuffers::SceneBuffers(vk::VulkanContext& ctx, const GpuScene& g, std::uint64_t bindingLimit) {
    auto add = [&](const char* name, const void* data, std::size_t bytes) {
        if (bytes > bindingLimit)
            throw Error(fmt::format("scene buffer '{}' of {} exceeds the maxStorageBufferRange of {} of device {} "
                                    "for one binding: the scene is too large for the Vulkan path",
                                    name, mib(bytes), mib(bindingLimit), ctx.info().name));
        buffers_.emplace_back(ctx, std::max<std::size_t>(bytes, 16), name);
        if (bytes > 0) {
            buffers_.back().upload(data, bytes);
        } else {
            std::uint8_t zero[16] = {};
            buffers_.back().upload(zero, sizeof zero);
        }
    };
    struct Header {
        shader::GpuCamera camera;
        shader::GpuSceneInfo info;
    } header{g.camera, g.info};
    static_assert(sizeof(Header) == sizeof(shader::GpuCamera) + sizeof(shader::GpuSceneInfo));
    auto bytesOf = [](const auto& v) { return v.size() * sizeof(v[0]); };
    buffers_.reserve(10);
    add("scene header", &header, sizeof header);
    add("scene instances", g.instances.data(), bytesOf(g.instances));
    add("scene bvh nodes", g.nodes.data(), bytesOf(g.nodes));
    add("scene triangles", g.triangles.data(), bytesOf(g.triangles));
    add("scene materials", g.materials.data(), bytesOf(g.materials));
    add("scene lights", g.lights.data(), bytesOf(g.lights));
    add("scene area lights", g.areaLights.data(), bytesOf(g.areaLights));
    add("scene light cdf", g.lightCdf.data(), bytesOf(g.lightCdf));
    add("scene images", g.images.data(), bytesOf(g.images));
    add("scene texture programs", g.texOps.data(), bytesOf(g.texOps));
}

void SceneBuffers::bind(vk::Kernel& kernel, std::uint32_t firstBinding) const {
    for (std::uint32_t b = 0; b < buffers_.size(); ++b) kernel.bind(firstBinding + b, buffers_[b]);
}

void traceDims(const GpuScene& g, std::uint32_t dimsA[4], std::uint32_t dimsB[4]) {
    for (int i = 0; i < 4; ++i) {
        dimsA[i] = g.dimIndex[i] >= 0 ? std::uint32_t(g.dimIndex[i]) : TR_NONE;
        dimsB[i] = i < 3 && g.dimIndex[4 + i] >= 0 ? std::uint32_t(g.dimIndex[4 + i]) : TR_NONE;
    }
}

}  // namespace kdar
