// cmd_crosscheck.cpp — `kdar crosscheck [SCENE] [render options]`: the Vulkan
// kd-tree path against the CPU reference on the same inputs, stage by stage
// (host/crosscheck/render_crosscheck.h): trace kernel, stage-1 samples, every
// wave's build / rounds / noise / splat arrays, final image. Exit 0 and
// "bit-identical" when all match; otherwise the first differing stage, wave,
// subspace, sample and field with both values in hex and their ULP distance,
// exit 1. No Vulkan device: a clear message (kdar::Error), exit 1.
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/job_options.h"
#include "crosscheck/render_crosscheck.h"
#include "job_settings.h"
#include "kdar/error.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"

namespace kdar::cli {

namespace {

struct CrosscheckCliOptions {
    JobOptions job;
    std::size_t traceSamples = 16384;
};

int runCrosscheck(CrosscheckCliOptions& o, const CLI::App& cmd) {
    if (o.job.device == "cpu") throw Error("crosscheck compares a Vulkan device with the CPU: --device cpu has nothing to compare");
    RenderJob job = makeJob(o.job, cmd);
    if (!job.devices.empty())
        throw Error("crosscheck compares one Vulkan device with the CPU reference: give --device gpu or lavapipe");
    Scene scene = loadScene(job.scenePath, LoadOptions{job.strict});
    const SamplerSettings s = resolveSettings(job, scene);
    checkMemoryEstimate(s, availableMemoryBytes());
    const RenderSpace space = deriveRenderSpace(scene);
    std::string why;
    std::unique_ptr<VulkanRenderDevice> device =
        VulkanRenderDevice::create(scene, space, s.width, s.height, s.seed, *vk::parseDevicePreference(o.job.device), &why);
    if (!device) throw Error(fmt::format("crosscheck needs a Vulkan device (--device {}): {}", o.job.device, why));
    fmt::print("crosscheck {}: {}x{}, {} spp, D = {}, seed {}, K = {}, u2 = {}, on {}\n", job.scenePath, s.width,
               s.height, s.spp, space.D(), s.seed, s.darts, s.u2, device->context().info().name);
    RenderCrosscheckOptions co;
    co.traceSamples = o.traceSamples;
    RenderCrosscheck r = crosscheckRender(scene, space, s, *device, co);
    fmt::print("{}", formatRenderCrosscheck(r));
    return r.identical() ? 0 : 1;
}

}  // namespace

Runner addCrosscheckCommand(CLI::App& app) {
    auto o = std::make_shared<CrosscheckCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "crosscheck", "Vulkan kd-tree path vs the CPU reference, stage by stage, bitwise");
    addJobOptions(*cmd, o->job, false);
    cmd->add_option("--trace-samples", o->traceSamples,
                    "random-sampler points for the trace-kernel check (0 = skip it)");
    return [o, cmd] { return runCrosscheck(*o, *cmd); };
}

}  // namespace kdar::cli
