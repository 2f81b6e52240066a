// pipeline.cpp — one compute pipeline per (SPIR-V, layout, work-group width)
// and device (see pipeline.h).
#include "vk/pipeline.h"

#include <algorithm>
#include <cstring>
#include <mutex>

#include "kdar/error.h"
#include "shaders/spirv_registry.h"
#include "vk/check.h"
#include "vk/device_state.h"

namespace kdar::vk::detail {

Pipeline::~Pipeline() {
    if (!s) return;
    const VolkDeviceTable& vk = s->vk;
    if (pipeline) vk.vkDestroyPipeline(s->device, pipeline, nullptr);
    if (layout) vk.vkDestroyPipelineLayout(s->device, layout, nullptr);
    if (setLayout) vk.vkDestroyDescriptorSetLayout(s->device, setLayout, nullptr);
    if (module) vk.vkDestroyShaderModule(s->device, module, nullptr);
}

namespace {

bool sameKey(const Pipeline& p, const SpirvBlob& blob, std::uint32_t bindings, std::uint32_t pushBytes,
             std::uint32_t localSizeX, const std::vector<std::uint32_t>& spec) {
    return p.bindings == bindings && p.pushBytes == pushBytes && p.localSizeX == localSizeX &&
           p.specConstants == spec &&
           p.code.size() * sizeof(std::uint32_t) == blob.sizeBytes &&
           std::memcmp(p.code.data(), blob.code, blob.sizeBytes) == 0;
}

void checkLimits(const DeviceState& s, const std::string& name, std::uint32_t bindings, std::uint32_t pushBytes,
                 std::uint32_t localSizeX) {
    // Beyond this limit the last bindings are silently unusable (lavapipe: 32).
    if (bindings > s.info.maxPerStageDescriptorStorageBuffers)
        throw Error("kernel '" + name + "' needs " + std::to_string(bindings) + " storage buffers; device " +
                    s.info.name + " allows " + std::to_string(s.info.maxPerStageDescriptorStorageBuffers) +
                    " per shader stage");
    if (pushBytes > s.info.maxPushConstantsSize)
        throw Error("kernel '" + name + "' needs " + std::to_string(pushBytes) + " bytes of push constants; device " +
                    s.info.name + " allows " + std::to_string(s.info.maxPushConstantsSize));
    if (pushBytes % 4 != 0)
        throw Error("kernel '" + name + "': push-constant size must be a multiple of 4, got " + std::to_string(pushBytes));
    const std::uint32_t most = std::min(s.info.maxComputeWorkGroupInvocations, s.info.maxComputeWorkGroupSize[0]);
    if (localSizeX > most)
        throw Error("kernel '" + name + "': work-group width " + std::to_string(localSizeX) + " exceeds " +
                    std::to_string(most) + " (maxComputeWorkGroupSize[0] / maxComputeWorkGroupInvocations) on "
                    "device " + s.info.name);
}

std::shared_ptr<Pipeline> createPipeline(DeviceState& s, const SpirvBlob& blob, std::uint32_t bindings,
                                         std::uint32_t pushBytes, std::uint32_t localSizeX,
                                         const std::vector<std::uint32_t>& spec) {
    auto p = std::make_shared<Pipeline>();
    p->s = &s;
    p->name = blob.name;
    p->code.assign(blob.code, blob.code + blob.sizeBytes / sizeof(std::uint32_t));
    p->bindings = bindings;
    p->pushBytes = pushBytes;
    p->localSizeX = localSizeX;
    p->specConstants = spec;
    const VolkDeviceTable& vk = s.vk;
    VkDevice dev = s.device;

    VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    mi.codeSize = blob.sizeBytes;
    mi.pCode = blob.code;
    vkCheck(vk.vkCreateShaderModule(dev, &mi, nullptr, &p->module), "vkCreateShaderModule(" + p->name + ")");
    s.setName(VK_OBJECT_TYPE_SHADER_MODULE, handleBits(p->module), p->name);

    std::vector<VkDescriptorSetLayoutBinding> lb(bindings);
    for (std::uint32_t i = 0; i < bindings; ++i)
        lb[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = bindings;
    li.pBindings = lb.data();
    vkCheck(vk.vkCreateDescriptorSetLayout(dev, &li, nullptr, &p->setLayout),
            "vkCreateDescriptorSetLayout(" + p->name + ")");
    s.setName(VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, handleBits(p->setLayout), p->name + " set layout");

    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &p->setLayout;
    pl.pushConstantRangeCount = pushBytes ? 1 : 0;
    pl.pPushConstantRanges = &push;
    vkCheck(vk.vkCreatePipelineLayout(dev, &pl, nullptr, &p->layout), "vkCreatePipelineLayout(" + p->name + ")");
    s.setName(VK_OBJECT_TYPE_PIPELINE_LAYOUT, handleBits(p->layout), p->name + " layout");

    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = p->module;
    ci.stage.pName = "main";
    // local_size_x_id = 0 in the shader: the work-group width, chosen per device
    // (0: the shader's own); constant_id 1, 2, ...: spec.
    std::vector<std::uint32_t> values;
    std::vector<VkSpecializationMapEntry> entries;
    for (std::uint32_t id = 0; id <= spec.size(); ++id) {
        if (id == 0 && localSizeX == 0) continue;
        entries.push_back({id, std::uint32_t(values.size() * sizeof(std::uint32_t)), sizeof(std::uint32_t)});
        values.push_back(id == 0 ? localSizeX : spec[id - 1]);
    }
    VkSpecializationInfo specInfo{std::uint32_t(entries.size()), entries.data(), values.size() * sizeof(std::uint32_t),
                                  values.data()};
    if (!entries.empty()) ci.stage.pSpecializationInfo = &specInfo;
    ci.layout = p->layout;
    vkCheck(vk.vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &p->pipeline),
            "vkCreateComputePipelines(" + p->name + ")");
    s.setName(VK_OBJECT_TYPE_PIPELINE, handleBits(p->pipeline), p->name);
    return p;
}

}  // namespace

std::shared_ptr<const Pipeline> sharedPipeline(DeviceState& s, const SpirvBlob& blob, std::uint32_t bindings,
                                               std::uint32_t pushBytes, std::uint32_t localSizeX,
                                               const std::vector<std::uint32_t>& specConstants) {
    checkLimits(s, blob.name, bindings, pushBytes, localSizeX);
    std::lock_guard<std::mutex> lock(s.pipelinesMutex);
    for (const auto& p : s.pipelines)
        if (sameKey(*p, blob, bindings, pushBytes, localSizeX, specConstants)) return p;
    s.pipelines.push_back(createPipeline(s, blob, bindings, pushBytes, localSizeX, specConstants));
    return s.pipelines.back();
}

}  // namespace kdar::vk::detail
