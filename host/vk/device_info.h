// device_info.h — what kdar knows about each Vulkan device, for device choice
// and `kdar info`.
//
// listVulkanDevices() never throws: without a loader or a device it returns
// an empty list and formatDeviceList() prints "no Vulkan devices".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <volk.h>

namespace kdar::vk {

// VkPhysicalDeviceFloatControlsProperties, the parts that decide whether the
// shaders' float math can match the CPU reference (DESIGN.md §5).
struct FloatControls {
    std::string denormBehaviorIndependence;  // "32-bit only" / "all" / "none"
    bool denormFlushToZeroFloat32 = false;
    bool denormPreserveFloat32 = false;
    bool roundingModeRTEFloat32 = false;
    bool signedZeroInfNanPreserveFloat32 = false;
};

struct VulkanDeviceInfo {
    std::string name;              // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    VkDriverId driverId = VkDriverId(0);
    std::string driverName;        // e.g. "llvmpipe"
    std::string driverInfo;        // e.g. "Mesa 22.3.6 (LLVM 15.0.6)"
    std::uint32_t apiVersion = 0;  // VK_MAKE_API_VERSION
    std::uint32_t subgroupSize = 0;
    std::uint64_t maxStorageBufferRange = 0;
    std::uint64_t maxMemoryAllocationSize = 0;
    std::uint32_t maxComputeWorkGroupInvocations = 0;
    std::uint32_t maxComputeWorkGroupCount[3] = {0, 0, 0};
    std::uint32_t maxComputeWorkGroupSize[3] = {0, 0, 0};
    std::uint32_t maxPushConstantsSize = 0;
    std::uint32_t maxPerStageDescriptorStorageBuffers = 0;  // lavapipe: 32
    std::uint64_t minStorageBufferOffsetAlignment = 0;
    float timestampPeriodNs = 0.0f;
    std::uint32_t timestampValidBits = 0;  // of the compute queue family
    std::int32_t computeQueueFamily = -1;  // -1: none
    bool hostVisibleDeviceLocal = false;   // a device-local memory type the host can map
    bool shaderInt64 = false;
    bool shaderBufferInt64Atomics = false;
    bool shaderSharedInt64Atomics = false;
    bool shaderFloat64 = false;
    bool scalarBlockLayout = false;
    FloatControls floatControls;
    bool usable = false;           // kdar can run its kernels on it
    std::string whyUnusable;       // "has no compute queue", ... when !usable

    bool isLavapipe() const;       // driver MESA_LLVMPIPE or a CPU-type device
    bool isGpu() const;            // discrete, integrated or virtual GPU
};

// "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other".
const char* deviceTypeName(VkPhysicalDeviceType type);

std::vector<VulkanDeviceInfo> listVulkanDevices();
std::string formatDeviceList(const std::vector<VulkanDeviceInfo>& devices);

namespace detail {
// Queries one device of a live instance (the instance's pointers are loaded).
VulkanDeviceInfo describeDevice(VkPhysicalDevice device);
}  // namespace detail

}  // namespace kdar::vk
