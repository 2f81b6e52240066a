// recorder.h — Recorder: one command buffer and its fence.
//
// Record dispatches and barriers, then submitAndWait(); the recorder is then
// empty and ready to record again. Work is batched: lavapipe pays ~30 µs per
// submit but ~5 µs per extra dispatch in one command buffer (docs/vulkan.md).
//
// Synchronisation is explicit and minimal: between two dispatches that touch
// the same data, call barrier("why") — a compute/transfer -> compute/transfer
// (and indirect-argument) memory barrier whose reason also appears as a debug
// label in validation messages and captures. submitAndWait() ends with a shader/transfer-write ->
// host-read barrier, so mapped buffers can be read right after it returns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <volk.h>

namespace kdar::vk {

class Buffer;
class Kernel;
class VulkanContext;
namespace detail {
struct DeviceState;
}

class Recorder {
public:
    explicit Recorder(VulkanContext& ctx, std::string name = "recorder");
    Recorder(Recorder&&) noexcept;
    Recorder& operator=(Recorder&&) noexcept;
    Recorder(const Recorder&) = delete;
    Recorder& operator=(const Recorder&) = delete;
    ~Recorder();

    // pushSize must equal kernel.pushConstantSize(); group counts are checked
    // against maxComputeWorkGroupCount (kdar::Error).
    void dispatch(Kernel& kernel, const void* push, std::size_t pushSize, std::uint32_t groupsX,
                  std::uint32_t groupsY = 1, std::uint32_t groupsZ = 1);
    // The group counts read by the device from `args` at `offset` (three
    // uints, vkCmdDispatchIndirect), written by an earlier dispatch: a
    // barrier() between them makes them visible. The counts must stay within
    // maxComputeWorkGroupCount, which the caller guarantees (the host cannot check).
    void dispatchIndirect(Kernel& kernel, const void* push, std::size_t pushSize, const Buffer& args,
                          VkDeviceSize offset);
    // Fills [offset, offset+bytes) of the buffer with a 32-bit pattern
    // (vkCmdFillBuffer; bytes = VK_WHOLE_SIZE: to the end). Needs a barrier before use.
    void fill(Buffer& buffer, std::uint32_t value, VkDeviceSize offset = 0, VkDeviceSize bytes = VK_WHOLE_SIZE);
    void barrier(const char* why);
    // Debug-label region around a group of commands (no-op without debug utils).
    void beginLabel(const char* name);
    void endLabel();

    void submitAndWait();

    VkCommandBuffer commandBuffer() const { return cmd_; }  // for Timer and extensions
    std::size_t recordedDispatches() const { return dispatches_; }
    double lastSubmitMs() const { return lastSubmitMs_; }  // host time of the last submit+wait
    const std::string& name() const { return name_; }

private:
    void release();
    void beginIfNeeded();
    void bindForDispatch(Kernel& kernel, const void* push, std::size_t pushSize);

    detail::DeviceState* s_ = nullptr;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    bool recording_ = false;
    std::size_t dispatches_ = 0;
    double lastSubmitMs_ = 0.0;
    std::string name_;
};

}  // namespace kdar::vk
