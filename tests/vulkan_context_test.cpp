// vulkan_context_test.cpp — device listing, device choice and the message log
// (host/vk/context.h, device_info.h).
#include <gtest/gtest.h>

#include <cstdio>

#include "kdar/error.h"
#include "vk/buffer.h"
#include "vk/context.h"
#include "vk/device_info.h"
#include "vulkan_fixture.h"

using namespace kdar::vk;
using kdar::vk::test::contains;
using kdar::vk::test::VulkanTest;

TEST(VulkanDevices, ListingFindsLavapipe) {
    std::vector<VulkanDeviceInfo> devices = listVulkanDevices();
    const VulkanDeviceInfo* lvp = nullptr;
    for (const VulkanDeviceInfo& d : devices)
        if (d.isLavapipe()) lvp = &d;
    ASSERT_NE(lvp, nullptr) << formatDeviceList(devices);
    EXPECT_TRUE(contains(lvp->name, "llvmpipe")) << lvp->name;
    EXPECT_EQ(lvp->driverId, VK_DRIVER_ID_MESA_LLVMPIPE);
    EXPECT_TRUE(lvp->usable) << lvp->whyUnusable;
    EXPECT_TRUE(lvp->shaderInt64);
    EXPECT_TRUE(lvp->shaderBufferInt64Atomics);
    EXPECT_GT(lvp->maxStorageBufferRange, 0u);
    EXPECT_GT(lvp->subgroupSize, 0u);
    EXPECT_GE(lvp->computeQueueFamily, 0);
    std::string text = formatDeviceList(devices);
    EXPECT_TRUE(contains(text, lvp->name)) << text;
    EXPECT_TRUE(contains(text, "usable by kdar: yes")) << text;
    EXPECT_TRUE(contains(text, "float controls:")) << text;
    std::printf("%s", text.c_str());
}

TEST(VulkanDevices, EmptyListSaysSo) {
    EXPECT_EQ(formatDeviceList({}), "no Vulkan devices\n");
}

TEST(VulkanDevices, GpuPreferenceNamesWhatWasFound) {
    std::vector<VulkanDeviceInfo> devices = listVulkanDevices();
    bool haveGpu = false;
    for (const VulkanDeviceInfo& d : devices) haveGpu |= d.isGpu() && d.usable;
    std::string why;
    std::optional<VulkanContext> c = VulkanContext::create(DevicePreference::Gpu, &why);
    if (haveGpu) {
        ASSERT_TRUE(c.has_value()) << why;
        EXPECT_TRUE(c->info().isGpu());
        return;
    }
    ASSERT_FALSE(c.has_value());
    EXPECT_TRUE(contains(why, "no GPU device (found: ")) << why;
    for (const VulkanDeviceInfo& d : devices) EXPECT_TRUE(contains(why, d.name)) << why;
    try {
        (void)VulkanContext::createOrThrow(DevicePreference::Gpu);
        ADD_FAILURE() << "createOrThrow(Gpu) succeeded without a GPU";
    } catch (const kdar::Error& e) {
        EXPECT_EQ(std::string(e.what()), why);
    }
}

TEST(VulkanDevices, CpuPreferenceGivesNoContext) {
    std::string why;
    EXPECT_FALSE(VulkanContext::create(DevicePreference::Cpu, &why).has_value());
    EXPECT_TRUE(contains(why, "CPU reference")) << why;
}

TEST(VulkanDevices, PreferenceNamesRoundTrip) {
    for (DevicePreference p : {DevicePreference::Auto, DevicePreference::Gpu, DevicePreference::Lavapipe,
                               DevicePreference::Cpu})
        EXPECT_EQ(parseDevicePreference(devicePreferenceName(p)), p);
    EXPECT_FALSE(parseDevicePreference("vulkan").has_value());
}

TEST_F(VulkanTest, ContextHasRequiredFeaturesAndOneComputeQueue) {
    const VulkanDeviceInfo& info = ctx->info();
    EXPECT_TRUE(info.usable);
    EXPECT_TRUE(info.shaderInt64);
    EXPECT_TRUE(info.shaderBufferInt64Atomics);
    EXPECT_NE(ctx->device(), VK_NULL_HANDLE);
    EXPECT_NE(ctx->queue(), VK_NULL_HANDLE);
    EXPECT_EQ(ctx->queueFamily(), uint32_t(info.computeQueueFamily));
    EXPECT_GT(ctx->instanceCreationMs(), 0.0);
    EXPECT_GT(ctx->deviceCreationMs(), 0.0);
    std::printf("device %s: instance %.2f ms, device %.2f ms\n", info.name.c_str(), ctx->instanceCreationMs(),
                ctx->deviceCreationMs());
    RecordProperty("instance_ms", std::to_string(ctx->instanceCreationMs()));
    RecordProperty("device_ms", std::to_string(ctx->deviceCreationMs()));
}

TEST_F(VulkanTest, ChildrenSurviveMovingTheContext) {
    Buffer buf(*ctx, 64, "moved-context buffer");
    VulkanContext moved = std::move(*ctx);
    std::vector<uint32_t> in(16), out(16, 0);
    for (uint32_t i = 0; i < 16; ++i) in[i] = i * 977u + 1u;
    buf.upload(in.data(), 64);
    buf.download(out.data(), 64);
    EXPECT_EQ(in, out);
    EXPECT_EQ(moved.validationMessageCount(), 0u);
    *ctx = std::move(moved);  // the fixture checks messages and destroys it
}

TEST_F(VulkanTest, MessengerRecordsEveryWarning) {
    ASSERT_TRUE(ctx->hasDebugUtils()) << "the loader provides VK_EXT_debug_utils";
    VkDebugUtilsMessengerCallbackDataEXT data{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CALLBACK_DATA_EXT};
    data.pMessageIdName = "kdar-test";
    data.pMessage = "injected by MessengerRecordsEveryWarning";
    vkSubmitDebugUtilsMessageEXT(ctx->instance(), VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT,
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT, &data);
    ASSERT_EQ(ctx->validationMessageCount(), 1u);
    EXPECT_TRUE(contains(ctx->validationMessages()[0], "injected by MessengerRecordsEveryWarning"));
    // Info messages are not warnings: not recorded.
    vkSubmitDebugUtilsMessageEXT(ctx->instance(), VK_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT,
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT, &data);
    EXPECT_EQ(ctx->validationMessageCount(), 1u);
    ctx->clearValidationMessages();
}

TEST_F(VulkanTest, ValidationLayerReportsMisuseWhenEnabled) {
    if (!ctx->validationRequested()) GTEST_SKIP() << "validation layer not requested (VK_INSTANCE_LAYERS)";
    // Size 0 is invalid (VUID-VkBufferCreateInfo-size-00912); the layer
    // reports it and does not pass the call down, so nothing is created.
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = 0;
    bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VkBuffer b = VK_NULL_HANDLE;
    VkResult r = ctx->vk().vkCreateBuffer(ctx->device(), &bi, nullptr, &b);
    if (r == VK_SUCCESS && b) ctx->vk().vkDestroyBuffer(ctx->device(), b, nullptr);
    ASSERT_GE(ctx->validationMessageCount(), 1u);
    EXPECT_TRUE(contains(kdar::vk::test::joinMessages(*ctx), "00912")) << kdar::vk::test::joinMessages(*ctx);
    ctx->clearValidationMessages();
}
