// kernel.cpp — a Kernel: its shared pipeline (vk/pipeline.cpp) and its own descriptor-set cache (see kernel.h).
#include "vk/kernel.h"

#include <algorithm>

#include <utility>
#include <vector>

#include "kdar/error.h"
#include "shaders/spirv_registry.h"
#include "vk/buffer.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/device_state.h"
#include "vk/pipeline.h"

namespace kdar::vk {

namespace {
// Sets per descriptor pool; a full pool is followed by another.
constexpr std::uint32_t kSetsPerPool = 16;

struct Slot {
    std::uint64_t bufferId = 0;  // 0: unbound
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    VkDeviceSize range = 0;
    bool operator==(const Slot&) const = default;
};

const SpirvBlob& lookup(const char* name) {
    const SpirvBlob* b = findSpirv(name);
    if (!b) throw Error(std::string("no embedded SPIR-V kernel named '") + name + "' (is it in shaders/CMakeLists.txt?)");
    return *b;
}
}  // namespace

struct Kernel::State {
    detail::DeviceState* s = nullptr;
    std::string name;
    std::uint32_t bindings = 0;
    std::uint32_t pushBytes = 0;
    std::shared_ptr<const detail::Pipeline> shared;  // module, layouts, pipeline (vk/pipeline.h)
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    std::vector<VkDescriptorPool> pools;
    std::uint32_t setsInLastPool = kSetsPerPool;
    std::vector<Slot> current;
    std::vector<std::pair<std::vector<Slot>, VkDescriptorSet>> cache;

    ~State() {
        if (!s) return;
        for (VkDescriptorPool p : pools) s->vk.vkDestroyDescriptorPool(s->device, p, nullptr);
    }

    VkDescriptorSet allocateSet() {
        if (setsInLastPool == kSetsPerPool) {
            VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * std::max(bindings, 1u)};
            VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
            pi.maxSets = kSetsPerPool;
            pi.poolSizeCount = 1;
            pi.pPoolSizes = &size;
            VkDescriptorPool pool = VK_NULL_HANDLE;
            vkCheck(s->vk.vkCreateDescriptorPool(s->device, &pi, nullptr, &pool), "vkCreateDescriptorPool(" + name + ")");
            pools.push_back(pool);
            setsInLastPool = 0;
            s->setName(VK_OBJECT_TYPE_DESCRIPTOR_POOL, detail::handleBits(pool), name + " descriptor pool");
        }
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pools.back();
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &setLayout;
        VkDescriptorSet set = VK_NULL_HANDLE;
        vkCheck(s->vk.vkAllocateDescriptorSets(s->device, &ai, &set), "vkAllocateDescriptorSets(" + name + ")");
        ++setsInLastPool;
        s->setName(VK_OBJECT_TYPE_DESCRIPTOR_SET, detail::handleBits(set),
                   name + " set " + std::to_string(cache.size()));
        return set;
    }
};

Kernel::Kernel(VulkanContext& ctx, const char* spirvName, std::uint32_t bindings, std::uint32_t pushBytes,
               std::uint32_t localSizeX, std::vector<std::uint32_t> specConstants)
    : Kernel(ctx, lookup(spirvName), bindings, pushBytes, localSizeX, std::move(specConstants)) {}

Kernel::Kernel(VulkanContext& ctx, const SpirvBlob& blob, std::uint32_t bindings, std::uint32_t pushBytes,
               std::uint32_t localSizeX, std::vector<std::uint32_t> specConstants)
    : k_(std::make_unique<State>()) {
    State& k = *k_;
    k.s = &ctx.state();
    k.name = blob.name;
    k.bindings = bindings;
    k.pushBytes = pushBytes;
    k.current.assign(bindings, Slot{});
    k.shared = detail::sharedPipeline(*k.s, blob, bindings, pushBytes, localSizeX, specConstants);
    k.setLayout = k.shared->setLayout;
    k.layout = k.shared->layout;
    k.pipeline = k.shared->pipeline;
}

Kernel::Kernel(Kernel&&) noexcept = default;
Kernel& Kernel::operator=(Kernel&&) noexcept = default;
Kernel::~Kernel() = default;

void Kernel::bind(std::uint32_t binding, const Buffer& buffer, VkDeviceSize offset, VkDeviceSize range) {
    State& k = *k_;
    const VulkanDeviceInfo& info = k.s->info;
    if (binding >= k.bindings)
        throw Error("kernel '" + k.name + "' has " + std::to_string(k.bindings) + " bindings; cannot bind " +
                    std::to_string(binding));
    if (offset > buffer.size())
        throw Error("kernel '" + k.name + "': offset " + std::to_string(offset) + " is past the end of buffer '" +
                    buffer.name() + "'");
    VkDeviceSize n = range == VK_WHOLE_SIZE ? buffer.size() - offset : range;
    if (n > buffer.size() - offset)
        throw Error("kernel '" + k.name + "': range of " + std::to_string(n) + " bytes at " + std::to_string(offset) +
                    " leaves buffer '" + buffer.name() + "' of " + std::to_string(buffer.size()) + " bytes");
    if (info.minStorageBufferOffsetAlignment && offset % info.minStorageBufferOffsetAlignment != 0)
        throw Error("kernel '" + k.name + "': offset " + std::to_string(offset) + " into '" + buffer.name() +
                    "' is not a multiple of minStorageBufferOffsetAlignment " +
                    std::to_string(info.minStorageBufferOffsetAlignment));
    if (n > info.maxStorageBufferRange)
        throw Error("kernel '" + k.name + "': binding " + std::to_string(n) + " bytes of '" + buffer.name() +
                    "' exceeds maxStorageBufferRange " + formatBytesExact(info.maxStorageBufferRange));
    // An empty buffer is still backed by 4 bytes (buffer.cpp): bind those.
    k.current[binding] = Slot{buffer.id(), buffer.handle(), offset, n == 0 ? 4 : n};
}

VkDescriptorSet Kernel::descriptorSetForDispatch() {
    State& k = *k_;
    for (std::uint32_t i = 0; i < k.bindings; ++i)
        if (k.current[i].bufferId == 0)
            throw Error("kernel '" + k.name + "': binding " + std::to_string(i) + " was never bound");
    for (const auto& [slots, set] : k.cache)
        if (slots == k.current) return set;
    VkDescriptorSet set = k.allocateSet();
    std::vector<VkDescriptorBufferInfo> infos(k.bindings);
    std::vector<VkWriteDescriptorSet> writes(k.bindings);
    for (std::uint32_t i = 0; i < k.bindings; ++i) {
        infos[i] = {k.current[i].buffer, k.current[i].offset, k.current[i].range};
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = set;
        writes[i].dstBinding = i;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[i].pBufferInfo = &infos[i];
    }
    k.s->vk.vkUpdateDescriptorSets(k.s->device, k.bindings, writes.data(), 0, nullptr);
    k.cache.emplace_back(k.current, set);
    return set;
}

std::size_t Kernel::descriptorSetCount() const { return k_->cache.size(); }
const std::string& Kernel::name() const { return k_->name; }
std::uint32_t Kernel::bindingCount() const { return k_->bindings; }
std::uint32_t Kernel::pushConstantSize() const { return k_->pushBytes; }
VkPipeline Kernel::pipeline() const { return k_->pipeline; }
VkPipelineLayout Kernel::layout() const { return k_->layout; }

}  // namespace kdar::vk
