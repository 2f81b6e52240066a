// vulkan_fixture.h — the fixture every Vulkan test uses: a fresh context per
// test, and a failure for ANY validation warning or error, including those
// reported while the context is destroyed (leak reports).
//
// KDAR_TEST_DEVICE=auto|gpu|lavapipe picks the device (default lavapipe: the
// device on which bit-exactness is required, DESIGN.md §5).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include "vk/context.h"
#include "vk/device_info.h"
#include "vk/message_log.h"

namespace kdar::vk::test {

inline DevicePreference testDevicePreference() {
    const char* env = std::getenv("KDAR_TEST_DEVICE");
    if (!env || !*env) return DevicePreference::Lavapipe;
    std::optional<DevicePreference> p = parseDevicePreference(env);
    return p ? *p : DevicePreference::Lavapipe;
}

// The name of that preference for a CLI flag: "lavapipe", "gpu" or "auto".
inline const char* testDeviceName() { return devicePreferenceName(testDevicePreference()); }

// True when the environment asks the validation layer for this feature
// (VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_..._EXT).
inline bool layerFeatureEnabled(const char* feature) {
    const char* env = std::getenv("VK_LAYER_ENABLES");
    return env && std::strstr(env, feature) != nullptr;
}

// A usable discrete/integrated/virtual GPU is present (tests of "no GPU" skip then).
inline bool gpuPresent() {
    for (const auto& d : listVulkanDevices())
        if (d.usable && d.isGpu()) return true;
    return false;
}

inline std::string joinMessages(const VulkanContext& ctx) {
    std::string all;
    for (const std::string& m : ctx.validationMessages()) all += m + "\n";
    return all;
}

class VulkanTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::string why;
        ctx = VulkanContext::create(testDevicePreference(), &why);
        ASSERT_TRUE(ctx.has_value()) << "no Vulkan context: " << why;
    }
    void TearDown() override {
        if (!ctx) return;
        EXPECT_EQ(ctx->validationMessageCount(), 0u) << joinMessages(*ctx);
        std::size_t before = MessageLog::processTotal();
        ctx.reset();
        EXPECT_EQ(MessageLog::processTotal(), before) << "validation messages while destroying the context";
    }
    std::optional<VulkanContext> ctx;
};

inline bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

}  // namespace kdar::vk::test
