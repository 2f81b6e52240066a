// buffer.cpp — allocation, direct mapping and the staging path (see buffer.h).
#include "vk/buffer.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <utility>

#include "kdar/error.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/device_state.h"

namespace kdar::vk {

namespace {
std::atomic<std::uint64_t> gNextId{1};

constexpr VkMemoryPropertyFlags kDirect =
    VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
constexpr VkMemoryPropertyFlags kStaging = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
// Staging copies move at most this much at once, so a large transfer never
// needs a second full-size allocation.
constexpr VkDeviceSize kStagingChunk = 16u << 20;

// A raw buffer + memory pair; used for the buffer itself and for staging.
struct Allocation {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
};

void destroy(detail::DeviceState& s, Allocation& a) {
    if (a.buffer) s.vk.vkDestroyBuffer(s.device, a.buffer, nullptr);
    if (a.memory) s.vk.vkFreeMemory(s.device, a.memory, nullptr);  // unmaps implicitly
    a = {};
}

// Tries memory types with all of `want`, in order; false when none fits or
// the allocation fails (a small BAR heap can be full: the caller falls back).
bool allocate(detail::DeviceState& s, VkDeviceSize size, VkBufferUsageFlags usage, VkMemoryPropertyFlags want,
              bool map, const std::string& name, Allocation& out) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = size;
    bi.usage = usage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    vkCheck(s.vk.vkCreateBuffer(s.device, &bi, nullptr, &out.buffer), "vkCreateBuffer('" + name + "')");
    VkMemoryRequirements req{};
    s.vk.vkGetBufferMemoryRequirements(s.device, out.buffer, &req);
    int type = s.findMemoryType(req.memoryTypeBits, want);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = uint32_t(type);
    if (type < 0 || s.vk.vkAllocateMemory(s.device, &ai, nullptr, &out.memory) != VK_SUCCESS) {
        destroy(s, out);
        return false;
    }
    try {
        vkCheck(s.vk.vkBindBufferMemory(s.device, out.buffer, out.memory, 0), "vkBindBufferMemory('" + name + "')");
        if (map) vkCheck(s.vk.vkMapMemory(s.device, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped),
                         "vkMapMemory('" + name + "')");
    } catch (...) {
        destroy(s, out);
        throw;
    }
    s.setName(VK_OBJECT_TYPE_BUFFER, detail::handleBits(out.buffer), name);
    s.setName(VK_OBJECT_TYPE_DEVICE_MEMORY, detail::handleBits(out.memory), name + " memory");
    return true;
}
}  // namespace

Buffer::Buffer(VulkanContext& ctx, VkDeviceSize size, std::string name, BufferMemory memory)
    : s_(&ctx.state()), size_(size), name_(std::move(name)), id_(gNextId++) {
    const VulkanDeviceInfo& info = s_->info;
    if (size > info.maxStorageBufferRange)
        throw Error("buffer '" + name_ + "' of " + formatBytesExact(size) + " exceeds the maxStorageBufferRange of " +
                    formatBytesExact(info.maxStorageBufferRange) + " of device " + info.name +
                    " for one binding: split the data over several buffers");
    if (info.maxMemoryAllocationSize && size > info.maxMemoryAllocationSize)
        throw Error("buffer '" + name_ + "' of " + formatBytesExact(size) + " exceeds the maxMemoryAllocationSize of " +
                    formatBytesExact(info.maxMemoryAllocationSize) + " of device " + info.name);
    // Vulkan forbids size 0; an empty buffer still gets a valid handle.
    VkDeviceSize allocSize = std::max<VkDeviceSize>(size, 4);
    // Indirect too: a kernel may write the group counts of a later dispatch
    // (the dart list, host/vk_kdtree/).
    const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
                                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    Allocation a;
    bool ok = memory == BufferMemory::Auto && allocate(*s_, allocSize, usage, kDirect, true, name_, a);
    if (!ok) ok = allocate(*s_, allocSize, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, false, name_, a);
    if (!ok) ok = allocate(*s_, allocSize, usage, 0, false, name_, a);  // any memory at all
    if (!ok) throw Error("out of device memory for buffer '" + name_ + "' of " + formatBytesExact(size));
    buffer_ = a.buffer;
    memory_ = a.memory;
    mapped_ = a.mapped;
}

Buffer::Buffer(Buffer&& o) noexcept
    : s_(std::exchange(o.s_, nullptr)),
      buffer_(std::exchange(o.buffer_, VK_NULL_HANDLE)),
      memory_(std::exchange(o.memory_, VK_NULL_HANDLE)),
      mapped_(std::exchange(o.mapped_, nullptr)),
      size_(std::exchange(o.size_, 0)),
      name_(std::move(o.name_)),
      id_(std::exchange(o.id_, 0)) {}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        release();
        s_ = std::exchange(o.s_, nullptr);
        buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        mapped_ = std::exchange(o.mapped_, nullptr);
        size_ = std::exchange(o.size_, 0);
        name_ = std::move(o.name_);
        id_ = std::exchange(o.id_, 0);
    }
    return *this;
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
    if (!s_) return;
    Allocation a{buffer_, memory_, mapped_};
    destroy(*s_, a);
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
}

void Buffer::checkRange(const char* op, VkDeviceSize bytes, VkDeviceSize offset) const {
    if (offset > size_ || bytes > size_ - offset)
        throw Error(std::string(op) + " of " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset) +
                    " is outside buffer '" + name_ + "' of " + std::to_string(size_) + " bytes");
}

void Buffer::upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset) {
    checkRange("upload", bytes, offset);
    if (bytes == 0) return;
    if (mapped_) {
        // Host-coherent: the next vkQueueSubmit makes the writes visible.
        std::memcpy(static_cast<char*>(mapped_) + offset, data, size_t(bytes));
        return;
    }
    Allocation staging;
    VkDeviceSize chunk = std::min(bytes, kStagingChunk);
    if (!allocate(*s_, chunk, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, kStaging, true, name_ + " upload staging", staging))
        throw Error("no host-visible memory to stage an upload to '" + name_ + "'");
    try {
        for (VkDeviceSize done = 0; done < bytes; done += chunk) {
            VkDeviceSize n = std::min(chunk, bytes - done);
            std::memcpy(staging.mapped, static_cast<const char*>(data) + done, size_t(n));
            s_->submitOnce("upload", [&](VkCommandBuffer cmd) {
                VkBufferCopy region{0, offset + done, n};
                s_->vk.vkCmdCopyBuffer(cmd, staging.buffer, buffer_, 1, &region);
                // The copy must finish before later compute work reads or
                // overwrites the buffer (later submissions on this queue).
                VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
                mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
                mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                   VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
                s_->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                                            1, &mb, 0, nullptr, 0, nullptr);
            });
        }
    } catch (...) {
        destroy(*s_, staging);
        throw;
    }
    destroy(*s_, staging);
}

void Buffer::download(void* data, VkDeviceSize bytes, VkDeviceSize offset) const {
    checkRange("download", bytes, offset);
    if (bytes == 0) return;
    if (mapped_) {
        // Recorder::submitAndWait ends with a shader-write -> host-read barrier.
        std::memcpy(data, static_cast<const char*>(mapped_) + offset, size_t(bytes));
        return;
    }
    Allocation staging;
    VkDeviceSize chunk = std::min(bytes, kStagingChunk);
    if (!allocate(*s_, chunk, VK_BUFFER_USAGE_TRANSFER_DST_BIT, kStaging, true, name_ + " download staging", staging))
        throw Error("no host-visible memory to stage a download from '" + name_ + "'");
    try {
        for (VkDeviceSize done = 0; done < bytes; done += chunk) {
            VkDeviceSize n = std::min(chunk, bytes - done);
            s_->submitOnce("download", [&](VkCommandBuffer cmd) {
                // Earlier compute/transfer writes (previous submissions) before the copy...
                VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
                before.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
                before.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
                s_->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                                            VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0, nullptr, 0, nullptr);
                VkBufferCopy region{offset + done, 0, n};
                s_->vk.vkCmdCopyBuffer(cmd, buffer_, staging.buffer, 1, &region);
                // ...and the copy made visible to the host.
                VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
                after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
                after.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
                s_->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                                            &after, 0, nullptr, 0, nullptr);
            });
            std::memcpy(static_cast<char*>(data) + done, staging.mapped, size_t(n));
        }
    } catch (...) {
        destroy(*s_, staging);
        throw;
    }
    destroy(*s_, staging);
}

}  // namespace kdar::vk
