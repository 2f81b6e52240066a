// recorder.cpp — command recording and submission (see recorder.h).
#include "vk/recorder.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "kdar/error.h"
#include "vk/buffer.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/device_state.h"
#include "vk/kernel.h"

namespace kdar::vk {

Recorder::Recorder(VulkanContext& ctx, std::string name) : s_(&ctx.state()), name_(std::move(name)) {
    const VolkDeviceTable& vk = s_->vk;
    try {
        VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pi.queueFamilyIndex = s_->queueFamily;
        vkCheck(vk.vkCreateCommandPool(s_->device, &pi, nullptr, &pool_), "vkCreateCommandPool(" + name_ + ")");
        VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        ai.commandPool = pool_;
        ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        ai.commandBufferCount = 1;
        vkCheck(vk.vkAllocateCommandBuffers(s_->device, &ai, &cmd_), "vkAllocateCommandBuffers(" + name_ + ")");
        VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        vkCheck(vk.vkCreateFence(s_->device, &fi, nullptr, &fence_), "vkCreateFence(" + name_ + ")");
    } catch (...) {
        release();
        throw;
    }
    s_->setName(VK_OBJECT_TYPE_COMMAND_POOL, detail::handleBits(pool_), name_ + " pool");
    s_->setName(VK_OBJECT_TYPE_COMMAND_BUFFER, detail::handleBits(cmd_), name_);
    s_->setName(VK_OBJECT_TYPE_FENCE, detail::handleBits(fence_), name_ + " fence");
}

Recorder::Recorder(Recorder&& o) noexcept
    : s_(std::exchange(o.s_, nullptr)),
      pool_(std::exchange(o.pool_, VK_NULL_HANDLE)),
      cmd_(std::exchange(o.cmd_, VK_NULL_HANDLE)),
      fence_(std::exchange(o.fence_, VK_NULL_HANDLE)),
      recording_(std::exchange(o.recording_, false)),
      dispatches_(std::exchange(o.dispatches_, 0)),
      lastSubmitMs_(o.lastSubmitMs_),
      name_(std::move(o.name_)) {}

Recorder& Recorder::operator=(Recorder&& o) noexcept {
    if (this != &o) {
        release();
        s_ = std::exchange(o.s_, nullptr);
        pool_ = std::exchange(o.pool_, VK_NULL_HANDLE);
        cmd_ = std::exchange(o.cmd_, VK_NULL_HANDLE);
        fence_ = std::exchange(o.fence_, VK_NULL_HANDLE);
        recording_ = std::exchange(o.recording_, false);
        dispatches_ = std::exchange(o.dispatches_, 0);
        lastSubmitMs_ = o.lastSubmitMs_;
        name_ = std::move(o.name_);
    }
    return *this;
}

Recorder::~Recorder() { release(); }

void Recorder::release() {
    if (!s_) return;
    // Never pending here: submitAndWait() waits for its own fence.
    if (fence_) s_->vk.vkDestroyFence(s_->device, fence_, nullptr);
    if (pool_) s_->vk.vkDestroyCommandPool(s_->device, pool_, nullptr);  // frees cmd_
    fence_ = VK_NULL_HANDLE;
    pool_ = VK_NULL_HANDLE;
    cmd_ = VK_NULL_HANDLE;
    s_ = nullptr;
}

void Recorder::beginIfNeeded() {
    if (recording_) return;
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkCheck(s_->vk.vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer(" + name_ + ")");
    recording_ = true;
    // A barrier's first scope reaches commands of earlier submissions on the queue;
    // the host's fence wait alone does not make one submission's shader writes
    // visible to the next one's shaders (a wave's stages span several submits).
    barrier("writes of earlier submissions -> this command buffer");
}

void Recorder::bindForDispatch(Kernel& kernel, const void* push, std::size_t pushSize) {
    if (pushSize != kernel.pushConstantSize())
        throw Error("dispatch of '" + kernel.name() + "': " + std::to_string(pushSize) +
                    " bytes of push constants given, the kernel declares " + std::to_string(kernel.pushConstantSize()));
    VkDescriptorSet set = kernel.descriptorSetForDispatch();  // may throw: before recording
    beginIfNeeded();
    const VolkDeviceTable& vk = s_->vk;
    if (s_->instance.hasDebugUtils() && vkCmdInsertDebugUtilsLabelEXT) {
        VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
        label.pLabelName = kernel.name().c_str();
        vkCmdInsertDebugUtilsLabelEXT(cmd_, &label);
    }
    vk.vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.pipeline());
    vk.vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.layout(), 0, 1, &set, 0, nullptr);
    if (pushSize) vk.vkCmdPushConstants(cmd_, kernel.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, uint32_t(pushSize), push);
}

void Recorder::dispatch(Kernel& kernel, const void* push, std::size_t pushSize, std::uint32_t gx, std::uint32_t gy,
                        std::uint32_t gz) {
    const std::uint32_t* maxG = s_->info.maxComputeWorkGroupCount;
    if (gx > maxG[0] || gy > maxG[1] || gz > maxG[2])
        throw Error("dispatch of '" + kernel.name() + "': " + std::to_string(gx) + "x" + std::to_string(gy) + "x" +
                    std::to_string(gz) + " workgroups exceeds the device's maxComputeWorkGroupCount " +
                    std::to_string(maxG[0]) + "x" + std::to_string(maxG[1]) + "x" + std::to_string(maxG[2]));
    bindForDispatch(kernel, push, pushSize);
    if (gx && gy && gz) s_->vk.vkCmdDispatch(cmd_, gx, gy, gz);  // zero groups: nothing to run
    ++dispatches_;
}

void Recorder::dispatchIndirect(Kernel& kernel, const void* push, std::size_t pushSize, const Buffer& args,
                                VkDeviceSize offset) {
    if (offset % 4 || offset > args.size() || args.size() - offset < 3 * sizeof(std::uint32_t))
        throw Error("indirect dispatch of '" + kernel.name() + "': offset " + std::to_string(offset) +
                    " must be a multiple of 4 with 12 bytes after it in '" + args.name() + "'");
    bindForDispatch(kernel, push, pushSize);
    s_->vk.vkCmdDispatchIndirect(cmd_, args.handle(), offset);
    ++dispatches_;
}

void Recorder::fill(Buffer& buffer, std::uint32_t value, VkDeviceSize offset, VkDeviceSize bytes) {
    VkDeviceSize n = bytes == VK_WHOLE_SIZE ? buffer.size() - std::min(offset, buffer.size()) : bytes;
    if (offset % 4 || n % 4 || offset > buffer.size() || n > buffer.size() - offset)
        throw Error("fill of '" + buffer.name() + "': offset " + std::to_string(offset) + " and size " +
                    std::to_string(n) + " must be multiples of 4 inside " + std::to_string(buffer.size()) + " bytes");
    if (n == 0) return;
    beginIfNeeded();
    s_->vk.vkCmdFillBuffer(cmd_, buffer.handle(), offset, n, value);
}

void Recorder::barrier(const char* why) {
    beginIfNeeded();
    if (s_->instance.hasDebugUtils() && vkCmdInsertDebugUtilsLabelEXT) {
        VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
        std::string text = std::string("barrier: ") + why;
        label.pLabelName = text.c_str();
        vkCmdInsertDebugUtilsLabelEXT(cmd_, &label);
    }
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                       VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
    const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
    // DRAW_INDIRECT: where vkCmdDispatchIndirect reads its group counts.
    s_->vk.vkCmdPipelineBarrier(cmd_, stages, stages | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, 0, 1, &mb, 0, nullptr, 0,
                                nullptr);
}

void Recorder::beginLabel(const char* name) {
    if (!s_->instance.hasDebugUtils() || !vkCmdBeginDebugUtilsLabelEXT) return;
    beginIfNeeded();
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name;
    vkCmdBeginDebugUtilsLabelEXT(cmd_, &label);
}

void Recorder::endLabel() {
    if (!s_->instance.hasDebugUtils() || !vkCmdEndDebugUtilsLabelEXT) return;
    beginIfNeeded();
    vkCmdEndDebugUtilsLabelEXT(cmd_);
}

void Recorder::submitAndWait() {
    beginIfNeeded();  // an empty submission is legal and measures the fixed cost
    const VolkDeviceTable& vk = s_->vk;
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    toHost.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vk.vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                            VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0, nullptr);
    vkCheck(vk.vkEndCommandBuffer(cmd_), "vkEndCommandBuffer(" + name_ + ")");
    recording_ = false;
    auto t0 = std::chrono::steady_clock::now();
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    vkCheck(vk.vkQueueSubmit(s_->queue, 1, &si, fence_), "vkQueueSubmit(" + name_ + ")");
    vkCheck(vk.vkWaitForFences(s_->device, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences(" + name_ + ")");
    lastSubmitMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    vkCheck(vk.vkResetFences(s_->device, 1, &fence_), "vkResetFences(" + name_ + ")");
    vkCheck(vk.vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer(" + name_ + ")");
    dispatches_ = 0;
}

}  // namespace kdar::vk
