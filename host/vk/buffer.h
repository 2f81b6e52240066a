// buffer.h — Buffer: one storage buffer and its memory.
//
// Memory rule (docs/vulkan.md): when the device has a memory type that is
// device-local AND host-visible+coherent (lavapipe's only type; UMA and
// resizable-BAR GPUs), the buffer lives there and is mapped for its whole
// life: upload/download are memcpy. Otherwise (discrete GPUs) it is
// device-local and upload/download go through a temporary staging buffer and
// a one-shot copy. BufferMemory::Staged forces the second path (tests run it
// on lavapipe too).
//
// One binding may not exceed maxStorageBufferRange (128 MiB on lavapipe):
// a larger buffer is refused with a kdar::Error naming both sizes; splitting
// data over several buffers is the caller's job.
//
// upload/download synchronise with the queue: call them only while no
// recorder that uses the buffer is pending (i.e. after submitAndWait).
#pragma once

#include <cstdint>
#include <string>

#include <volk.h>

namespace kdar::vk {

class VulkanContext;
namespace detail {
struct DeviceState;
}

enum class BufferMemory { Auto, Staged };

class Buffer {
public:
    Buffer(VulkanContext& ctx, VkDeviceSize size, std::string name, BufferMemory memory = BufferMemory::Auto);
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;
    ~Buffer();

    // Copies bytes at `offset`; throws kdar::Error when out of range.
    void upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
    void download(void* data, VkDeviceSize bytes, VkDeviceSize offset = 0) const;

    VkDeviceSize size() const { return size_; }
    VkBuffer handle() const { return buffer_; }
    const std::string& name() const { return name_; }
    bool isMapped() const { return mapped_ != nullptr; }  // the direct (no staging) path
    // Unique per process and never reused (unlike VkBuffer handles): Kernel
    // keys its descriptor sets on it.
    std::uint64_t id() const { return id_; }

private:
    void release();
    void checkRange(const char* op, VkDeviceSize bytes, VkDeviceSize offset) const;

    detail::DeviceState* s_ = nullptr;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    void* mapped_ = nullptr;
    VkDeviceSize size_ = 0;
    std::string name_;
    std::uint64_t id_ = 0;
};

}  // namespace kdar::vk
