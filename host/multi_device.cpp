// multi_device.cpp — see multi_device.h.
#include "multi_device.h"

#include <sstream>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scaleout/thread_exchange.h"
#include "vk/device_info.h"

namespace kdar {

std::vector<DeviceSlot> parseDeviceList(const std::string& text) {
    std::vector<DeviceSlot> slots;
    if (text == "all") {
        unsigned gpus = 0;
        for (const vk::VulkanDeviceInfo& d : vk::listVulkanDevices())
            if (d.isGpu() && d.usable) slots.push_back({DeviceChoice::Gpu, gpus++});
        if (slots.empty())
            throw Error("--device all: no usable Vulkan GPU (`kdar info` lists the devices; lavapipe is used only "
                        "when named)");
        return slots;
    }
    std::stringstream in(text);
    unsigned nextGpu = 0;
    for (std::string item; std::getline(in, item, ',');) {
        if (item == "gpu") {
            slots.push_back({DeviceChoice::Gpu, nextGpu++});
        } else if (item.rfind("gpu:", 0) == 0 && item.size() > 4 &&
                   item.find_first_not_of("0123456789", 4) == std::string::npos && item.size() < 10) {
            slots.push_back({DeviceChoice::Gpu, unsigned(std::stoul(item.substr(4)))});
        } else if (item == "lavapipe") {
            slots.push_back({DeviceChoice::Lavapipe, 0});
        } else {
            throw Error(fmt::format("--device {}: '{}' cannot be one of several devices: a list holds gpu, gpu:N and "
                                    "lavapipe (the CPU reference is one per process: several CPU workers are MPI "
                                    "ranks, docs/scale-out.md)",
                                    text, item));
        }
    }
    return slots;
}

DeviceSet openDevices(const Scene& scene, const RenderSpace& space, const SamplerSettings& s,
                      const std::vector<DeviceSlot>& slots) {
    DeviceSet set;
    for (size_t i = 0; i < slots.size(); ++i) {
        const DeviceSlot& slot = slots[i];
        std::string why;
        auto device = VulkanRenderDevice::create(
            scene, space, s.width, s.height, s.seed,
            slot.kind == DeviceChoice::Lavapipe ? vk::DevicePreference::Lavapipe : vk::DevicePreference::Gpu, &why,
            {}, slot.ordinal);
        if (!device)
            throw Error(fmt::format("--device entry {} ({}{}): {}", i + 1, deviceName(slot.kind),
                                    slot.kind == DeviceChoice::Gpu ? fmt::format(":{}", slot.ordinal) : "", why));
        set.names += (set.names.empty() ? "" : " + ") + device->context().info().name;
        set.devices.push_back(std::move(device));
    }
    return set;
}

RenderResult renderKdTreeOnDevices(DeviceSet& set, const SamplerSettings& s) {
    const int n = int(set.devices.size());
    std::vector<RenderResult> results(static_cast<size_t>(n));
    scaleout::ThreadExchangeHub::run(n, [&](int w, SubspaceExchange& exchange) {
        SamplerSettings mine = s;
        if (w != 0) mine.progress = nullptr;  // worker 0 reports
        VulkanRenderDevice& d = *set.devices[size_t(w)];
        exchange.setDevice(d.context().info().name);
        results[size_t(w)] = renderKdTree(d.stage1Integrand(), mine, d.waveBackend(), exchange);
    });
    return std::move(results[0]);
}

}  // namespace kdar
