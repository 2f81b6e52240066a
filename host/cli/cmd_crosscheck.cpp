// cmd_crosscheck.cpp — `kdar crosscheck [SCENE]`: the trace stage on a Vulkan
// device against the C++ shared tracer, bitwise (host/crosscheck/). Points are
// the random sampler's for the scene at --res/--spp/--seed (at most --samples).
// Exit 0 and "bit-identical" when every field of every sample matches; else
// the first difference, the count and the max ULP distance, exit 1. No
// Vulkan device: a clear message (kdar::Error), exit 1.
#include <regex>

#include <fmt/format.h>

#include "cli/commands.h"
#include "crosscheck/crosscheck.h"
#include "kdar/error.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"

namespace kdar::cli {

namespace {

struct CrosscheckCliOptions {
    std::string scene;
    std::string resolution;
    int spp = 1;
    std::uint32_t seed = 0;
    std::size_t samples = 0;
    std::string device = "auto";
};

void parseResolution(const std::string& text, int& w, int& h) {
    std::smatch m;
    static const std::regex re(R"(^\s*(\d+)\s*[xX]\s*(\d+)\s*$)");
    if (!std::regex_match(text, m, re))
        throw Error(fmt::format("--res '{}': expected WIDTHxHEIGHT, e.g. 40x30", text));
    w = std::stoi(m[1]);
    h = std::stoi(m[2]);
    if (w <= 0 || h <= 0) throw Error(fmt::format("--res {}: width and height must be positive", text));
    if (double(w) * double(h) > double(1 << 28))
        throw Error(fmt::format("--res {}: more than 2^28 pixels is not supported", text));
}

int runCrosscheck(const CrosscheckCliOptions& o) {
    const std::string path = o.scene.empty() ? defaultScenePath() : o.scene;
    Scene scene = loadScene(path);
    CrosscheckOptions c;
    c.width = scene.film.width;
    c.height = scene.film.height;
    if (!o.resolution.empty()) parseResolution(o.resolution, c.width, c.height);
    c.spp = o.spp;
    c.seed = o.seed;
    c.maxSamples = o.samples;
    vk::DevicePreference pref = *vk::parseDevicePreference(o.device);
    std::string why;
    std::optional<vk::VulkanContext> ctx = vk::VulkanContext::create(pref, &why);
    if (!ctx) throw Error(fmt::format("crosscheck needs a Vulkan device (--device {}): {}", o.device, why));
    RenderSpace space = deriveRenderSpace(scene);
    fmt::print("crosscheck {} at {}x{}, {} spp, seed {}\n", path, c.width, c.height, c.spp, c.seed);
    CrosscheckReport r = crosscheckTrace(scene, space, c, *ctx);
    fmt::print("{}", formatCrosscheck(r));
    return r.identical() ? 0 : 1;
}

}  // namespace

Runner addCrosscheckCommand(CLI::App& app) {
    auto o = std::make_shared<CrosscheckCliOptions>();
    CLI::App* cmd = app.add_subcommand("crosscheck", "Trace on a Vulkan device vs the C++ shared tracer, bitwise");
    cmd->add_option("scene", o->scene, "pbrt-v4 scene (default: scenes/default.pbrt)");
    cmd->add_option("--res", o->resolution, "resolution WIDTHxHEIGHT (default: the scene's)");
    cmd->add_option("--spp", o->spp, "random-sampler samples per pixel")->check(CLI::Range(1, 1 << 20));
    cmd->add_option("--seed", o->seed, "random seed");
    cmd->add_option("--samples", o->samples, "compare at most N samples (0 = all)");
    cmd->add_option("--device", o->device, "lavapipe|gpu|auto")->check(CLI::IsMember({"lavapipe", "gpu", "auto"}));
    return [o] { return runCrosscheck(*o); };
}

}  // namespace kdar::cli
