// device_info.cpp — device queries, the usability rule, and the listing for
// `kdar info` (see device_info.h).
#include "vk/device_info.h"

#include <cstdio>
#include <exception>

#include "vk/check.h"
#include "vk/instance.h"

namespace kdar::vk {

bool VulkanDeviceInfo::isLavapipe() const {
    return driverId == VK_DRIVER_ID_MESA_LLVMPIPE || type == VK_PHYSICAL_DEVICE_TYPE_CPU;
}

bool VulkanDeviceInfo::isGpu() const {
    return type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU || type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ||
           type == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU;
}

const char* deviceTypeName(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
        default: return "other";
    }
}

namespace {
const char* denormIndependence(VkShaderFloatControlsIndependence v) {
    switch (v) {
        case VK_SHADER_FLOAT_CONTROLS_INDEPENDENCE_32_BIT_ONLY: return "32-bit only";
        case VK_SHADER_FLOAT_CONTROLS_INDEPENDENCE_ALL: return "all";
        case VK_SHADER_FLOAT_CONTROLS_INDEPENDENCE_NONE: return "none";
        default: return "unknown";
    }
}

// The first reason kdar cannot use the device, or "" when it can.
std::string unusableReason(const VulkanDeviceInfo& d) {
    if (d.apiVersion < VK_API_VERSION_1_2)
        return "supports only Vulkan " + std::to_string(VK_API_VERSION_MAJOR(d.apiVersion)) + "." +
               std::to_string(VK_API_VERSION_MINOR(d.apiVersion)) + " (kdar needs 1.2)";
    if (d.computeQueueFamily < 0) return "has no compute queue";
    return "";  // the kernels use 32-bit integers and floats only (no int64 since the per-pixel accumulators)
}
}  // namespace

namespace detail {

VulkanDeviceInfo describeDevice(VkPhysicalDevice device) {
    VulkanDeviceInfo d;
    VkPhysicalDeviceProperties basic{};
    vkGetPhysicalDeviceProperties(device, &basic);
    d.name = basic.deviceName;
    d.type = basic.deviceType;
    d.apiVersion = basic.apiVersion;
    const VkPhysicalDeviceLimits& lim = basic.limits;
    d.maxStorageBufferRange = lim.maxStorageBufferRange;
    d.maxComputeWorkGroupInvocations = lim.maxComputeWorkGroupInvocations;
    for (int i = 0; i < 3; ++i) d.maxComputeWorkGroupSize[i] = lim.maxComputeWorkGroupSize[i];
    for (int i = 0; i < 3; ++i) d.maxComputeWorkGroupCount[i] = lim.maxComputeWorkGroupCount[i];
    d.maxPushConstantsSize = lim.maxPushConstantsSize;
    d.maxPerStageDescriptorStorageBuffers = lim.maxPerStageDescriptorStorageBuffers;
    d.minStorageBufferOffsetAlignment = lim.minStorageBufferOffsetAlignment;
    d.timestampPeriodNs = lim.timestampPeriod;

    VkPhysicalDeviceFeatures features{};
    vkGetPhysicalDeviceFeatures(device, &features);
    d.shaderInt64 = features.shaderInt64;
    d.shaderFloat64 = features.shaderFloat64;

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &nq, families.data());
    // Prefer a compute family without graphics (a dedicated async-compute
    // queue on GPUs); else the first family that has compute.
    for (uint32_t i = 0; i < nq; ++i) {
        if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
        bool dedicated = !(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT);
        if (d.computeQueueFamily < 0 || dedicated) {
            d.computeQueueFamily = int32_t(i);
            d.timestampValidBits = families[i].timestampValidBits;
            if (dedicated) break;
        }
    }

    VkPhysicalDeviceMemoryProperties mem{};
    vkGetPhysicalDeviceMemoryProperties(device, &mem);
    const VkMemoryPropertyFlags direct = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                         VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    for (uint32_t i = 0; i < mem.memoryTypeCount; ++i)
        if ((mem.memoryTypes[i].propertyFlags & direct) == direct) d.hostVisibleDeviceLocal = true;

    // The 1.1/1.2 structures may only be chained on a 1.2 device.
    if (basic.apiVersion >= VK_API_VERSION_1_2) {
        VkPhysicalDeviceVulkan12Properties p12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_PROPERTIES};
        VkPhysicalDeviceVulkan11Properties p11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_PROPERTIES};
        VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
        p12.pNext = &p11;
        p11.pNext = &m3;
        VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
        props.pNext = &p12;
        vkGetPhysicalDeviceProperties2(device, &props);
        d.driverId = p12.driverID;
        d.driverName = p12.driverName;
        d.driverInfo = p12.driverInfo;
        d.subgroupSize = p11.subgroupSize;
        d.maxMemoryAllocationSize = m3.maxMemoryAllocationSize;
        d.floatControls.denormBehaviorIndependence = denormIndependence(p12.denormBehaviorIndependence);
        d.floatControls.denormFlushToZeroFloat32 = p12.shaderDenormFlushToZeroFloat32;
        d.floatControls.denormPreserveFloat32 = p12.shaderDenormPreserveFloat32;
        d.floatControls.roundingModeRTEFloat32 = p12.shaderRoundingModeRTEFloat32;
        d.floatControls.signedZeroInfNanPreserveFloat32 = p12.shaderSignedZeroInfNanPreserveFloat32;

        VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
        VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
        f2.pNext = &f12;
        vkGetPhysicalDeviceFeatures2(device, &f2);
        d.shaderBufferInt64Atomics = f12.shaderBufferInt64Atomics;
        d.shaderSharedInt64Atomics = f12.shaderSharedInt64Atomics;
        d.scalarBlockLayout = f12.scalarBlockLayout;
    }
    d.whyUnusable = unusableReason(d);
    d.usable = d.whyUnusable.empty();
    return d;
}

}  // namespace detail

std::vector<VulkanDeviceInfo> listVulkanDevices() {
    try {
        Instance instance(nullptr);
        uint32_t n = 0;
        if (vkEnumeratePhysicalDevices(instance.handle(), &n, nullptr) < 0) return {};
        std::vector<VkPhysicalDevice> devices(n);
        if (vkEnumeratePhysicalDevices(instance.handle(), &n, devices.data()) < 0) return {};
        std::vector<VulkanDeviceInfo> out;
        for (uint32_t i = 0; i < n; ++i) out.push_back(detail::describeDevice(devices[i]));
        return out;
    } catch (const std::exception&) {
        return {};  // no loader / too old / instance failed: "no Vulkan devices"
    }
}

std::string formatDeviceList(const std::vector<VulkanDeviceInfo>& devices) {
    if (devices.empty()) return "no Vulkan devices\n";
    std::string out;
    auto yes = [](bool b) { return b ? "yes" : "no"; };
    char line[512];
    for (size_t i = 0; i < devices.size(); ++i) {
        const VulkanDeviceInfo& d = devices[i];
        std::snprintf(line, sizeof line, "device %zu: %s (%s)\n", i, d.name.c_str(), deviceTypeName(d.type));
        out += line;
        std::snprintf(line, sizeof line, "  driver: %s %s, Vulkan %u.%u.%u\n", d.driverName.c_str(),
                      d.driverInfo.c_str(), VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion),
                      VK_API_VERSION_PATCH(d.apiVersion));
        out += line;
        std::snprintf(line, sizeof line,
                      "  subgroup size %u, max workgroup invocations %u, max storage buffer range %s, push "
                      "constants %u bytes\n",
                      d.subgroupSize, d.maxComputeWorkGroupInvocations, formatBytesExact(d.maxStorageBufferRange).c_str(),
                      d.maxPushConstantsSize);
        out += line;
        std::snprintf(line, sizeof line, "  int64 %s, int64 buffer atomics %s, float64 %s, host-mapped device memory %s\n",
                      yes(d.shaderInt64), yes(d.shaderBufferInt64Atomics), yes(d.shaderFloat64),
                      yes(d.hostVisibleDeviceLocal));
        out += line;
        const FloatControls& fc = d.floatControls;
        std::snprintf(line, sizeof line,
                      "  float controls: denorm independence %s, fp32 flush-to-zero %s, denorm preserve %s, "
                      "RTE %s, signed zero/inf/nan preserve %s\n",
                      fc.denormBehaviorIndependence.c_str(), yes(fc.denormFlushToZeroFloat32),
                      yes(fc.denormPreserveFloat32), yes(fc.roundingModeRTEFloat32),
                      yes(fc.signedZeroInfNanPreserveFloat32));
        out += line;
        out += d.usable ? "  usable by kdar: yes\n" : "  usable by kdar: no, " + d.whyUnusable + "\n";
    }
    return out;
}

}  // namespace kdar::vk
