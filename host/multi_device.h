// multi_device.h — a kd-tree render over several Vulkan devices of one
// process (`--device all`, `--device gpu,gpu`, `--device lavapipe,lavapipe`;
// docs/scale-out.md): one VulkanRenderDevice per device (its own context,
// queue and buffers), one worker thread each, the subspaces spread by the
// balancer and folded by worker 0 (scaleout/thread_exchange.h): the image is
// bitwise that of one device.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "kdar/render_job.h"
#include "kdar/sampler.h"
#include "scene/scene.h"
#include "vk_kdtree/vulkan_render_device.h"

namespace kdar {

// "all" → every usable Vulkan GPU; else a comma-separated list of gpu, gpu:N
// and lavapipe ("gpu" entries take the GPUs in order; lavapipe entries share
// the one CPU device, for tests). Throws kdar::Error naming a bad entry.
std::vector<DeviceSlot> parseDeviceList(const std::string& text);

struct DeviceSet {
    std::vector<std::unique_ptr<VulkanRenderDevice>> devices;
    std::string names;  // "NVIDIA H100 + NVIDIA H100"
};

// Opens every slot's device for the scene; kdar::Error naming the one that
// is missing.
DeviceSet openDevices(const Scene& scene, const RenderSpace& space, const SamplerSettings& s,
                      const std::vector<DeviceSlot>& slots);

RenderResult renderKdTreeOnDevices(DeviceSet& set, const SamplerSettings& s);

}  // namespace kdar
