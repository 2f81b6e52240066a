// cmd_info.cpp — `kdar info [SCENE]`: the scene's render space (each dimension
// with the reason it is present), resolution, spp, triangle and light counts,
// the shading features the Vulkan trace kernel is specialized for, and the
// Vulkan devices kdar can see with the features it uses. The
// "approximated:" lines are Scene::approximations, all recorded while loading
// (material clamps included), so they are exactly the warnings `kdar render` prints.
#include <fmt/format.h>

#include "cli/commands.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/gpu_scene.h"
#include "tracer/image_lights.h"
#include "tracer/gpu_textures.h"
#include "tracer/trace_features.h"
#include "vk/device_info.h"

namespace kdar::cli {

namespace {

struct InfoOptions {
    std::string scene;
    bool strict = false;
    bool noDevices = false;
};

void printScene(const InfoOptions& o) {
    std::string path = o.scene.empty() ? defaultScenePath() : o.scene;
    Scene scene = loadScene(path, LoadOptions{o.strict});
    RenderSpace space = deriveRenderSpace(scene);
    checkEnvironmentMaps(scene);  // the errors a render would give for its maps
    checkTextureImages(scene);    // ... and for its texture images
    checkImageLights(scene);      // ... and its goniometric and projection lights' images
    int point = 0, spot = 0, gonio = 0, projection = 0, distant = 0, infinite = 0, image = 0;
    for (const Light& l : scene.lights) {
        point += l.kind == LightKind::Point;
        spot += l.kind == LightKind::Spot;
        gonio += l.kind == LightKind::Goniometric;
        projection += l.kind == LightKind::Projection;
        distant += l.kind == LightKind::Distant;
        infinite += l.kind == LightKind::Infinite || l.kind == LightKind::ImageInfinite;
        image += l.kind == LightKind::ImageInfinite;
    }
    fmt::print("scene: {}\n", path);
    fmt::print("resolution: {}x{}\n", scene.film.width, scene.film.height);
    if (scene.film.cropWidth > 0)
        fmt::print("crop window: {}x{} pixels at ({}, {}), the image written\n", scene.film.cropWidth,
                   scene.film.cropHeight, scene.film.cropX, scene.film.cropY);
    if (scene.film.maxComponentValue > 0.0f)
        fmt::print("sample clamp: largest CIE XYZ component at most {:g} (maxcomponentvalue)\n",
                   scene.film.maxComponentValue);
    if (scene.film.whiteBalanceKelvin > 0.0f)
        fmt::print("white balance: from {:g} K to sRGB's D65 white (whitebalance)\n", scene.film.whiteBalanceKelvin);
    if (scene.film.iso != 100.0f || scene.film.scale != 1.0f ||
        scene.camera.shutterClose - scene.camera.shutterOpen != 1.0f) {
        fmt::print("imaging ratio: {:g} (exposure time {:g} x iso {:g} / 100 x film scale {:g}), applied to the "
                   "emitters\n",
                   imagingRatio(scene.film, scene.camera), exposureTime(scene.camera), scene.film.iso,
                   scene.film.scale);
    }
    fmt::print("spp: {}\n", scene.samplesPerPixel);
    fmt::print("D: {}\n", space.D());
    for (int i = 0; i < space.D(); ++i) fmt::print("  {:<3} {}\n", dimName(space.dims[i]), space.reasons[i]);
    if (scene.camera.realistic) {  // pbrt's RealisticCamera: what its lens file and focusing gave
        float stop = 0.0f;
        for (const glm::vec4& e : scene.camera.lensElements)
            if (e.x == 0.0f) stop = 2.0f * e.w;
        fmt::print("lens: {} interfaces, aperture stop {:g} mm, the film {:g} mm behind the rear one (focused at {:g})\n",
                   scene.camera.lensElements.size(), 1000.0 * stop, 1000.0 * scene.camera.lensElements.back().y,
                   scene.camera.focalDistance);
    }
    fmt::print("shapes: {}\n", scene.shapes.size());
    fmt::print("triangles: {}\n", scene.triangleCount());
    fmt::print("lights: {} area, {} point, {} spot, {} goniometric, {} projection, {} distant, {} infinite ({} image)\n",
               scene.areaLightCount(), point, spot, gonio, projection, distant, infinite, image);
    if (scene.integratorName.empty())
        fmt::print("integrator: {}\n", noIntegratorNote());
    else if (scene.maxDepth == 1)
        fmt::print("integrator: direct lighting (Integrator \"{}\", maxdepth 1)\n", scene.integratorName);
    else
        fmt::print("integrator: path tracing, maxdepth {} (Integrator \"{}\")\n", scene.maxDepth, scene.integratorName);
    // What the Vulkan trace kernel is compiled for (shaders/tracer/features.h).
    fmt::print("shading features: {}\n",
               traceFeatureNames(traceFeatures(buildGpuScene(scene, space, scene.film.width, scene.film.height))));
    for (const std::string& a : scene.approximations) fmt::print("approximated: {}\n", a);
}

}  // namespace

Runner addInfoCommand(CLI::App& app) {
    auto o = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand("info", "Print a scene's render space and the Vulkan devices");
    cmd->add_option("scene", o->scene, "pbrt-v4 scene file (default: scenes/default.pbrt)");
    cmd->add_flag("--strict", o->strict, "approximated scene features are errors");
    cmd->add_flag("--no-devices", o->noDevices, "do not list Vulkan devices");
    return [o] {
        printScene(*o);
        if (!o->noDevices) fmt::print("{}", vk::formatDeviceList(vk::listVulkanDevices()));
        return 0;
    };
}

}  // namespace kdar::cli
