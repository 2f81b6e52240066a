// scene_extremes.h — what the scene extremes tests share (scene_geometry_extremes_test.cpp,
// scene_camera_extremes_test.cpp): writing a scene, rendering it through both CPU
// tracers and both samplers, and comparing images.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "kdar/error.h"
#include "kdar/render_job.h"
#include "run_cli.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using namespace kdar;
using kdar::test::CliRun;
using kdar::test::TempDir;

namespace kdar::test::scene_extremes {

constexpr int kW = 16, kH = 12;
constexpr double kPi = 3.14159265358979323846;

struct Config {
    TracerChoice tracer;
    SamplerKind sampler;
    const char* name;
};
const Config kConfigs[] = {
    {TracerChoice::Embree, SamplerKind::KdTree, "embree kdtree"},
    {TracerChoice::Embree, SamplerKind::Random, "embree random"},
    {TracerChoice::Shared, SamplerKind::KdTree, "shared kdtree"},
    {TracerChoice::Shared, SamplerKind::Random, "shared random"},
};

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

inline std::string writeScene(const TempDir& dir, const std::string& name, const std::string& text) {
    const std::string path = dir.file(name);
    std::ofstream(path) << text;
    return path;
}

// The render of `path` on the CPU, kW x kH unless the scene is rendered larger.
inline RenderOutcome render(const std::string& path, const Config& c, int spp = 8, int W = kW, int H = kH) {
    RenderJob job;
    job.scenePath = path;
    job.device = DeviceChoice::Cpu;
    job.tracer = c.tracer;
    job.sampler = c.sampler;
    job.width = W;
    job.height = H;
    job.spp = spp;
    job.settings.seed = 7;
    job.settings.validate = true;
    return renderScene(job);
}

// Every value finite and no sample removed as non-finite.
inline void expectClean(const RenderOutcome& o, const std::string& what) {
    EXPECT_EQ(o.result.stats.get("nonfinite"), 0.0) << what;
    for (size_t i = 0; i < o.result.image.rgb.size(); ++i)
        ASSERT_TRUE(std::isfinite(o.result.image.rgb[i])) << what << " value " << i;
}

inline float red(const Image& img, int x, int y) { return img.rgb[(size_t(y) * img.width + x) * 3]; }

inline double meanRed(const Image& img) {
    double s = 0.0;
    for (size_t p = 0; p < img.pixelCount(); ++p) s += img.rgb[p * 3];
    return s / double(img.pixelCount());
}

// Largest |a - b| / (|b| + floor) over every channel.
inline double maxRelDiff(const Image& a, const Image& b, double floor) {
    double m = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i)
        m = std::max(m, std::fabs(double(a.rgb[i]) - b.rgb[i]) / (std::fabs(double(b.rgb[i])) + floor));
    return m;
}

inline double maxValue(const Image& a) {
    double m = 0.0;
    for (float v : a.rgb) m = std::max(m, double(v));
    return m;
}

inline std::string film() {
    return fmt::format("Film \"rgb\" \"integer xresolution\" [{}] \"integer yresolution\" [{}] \"string filename\" [\"x.exr\"]\n",
                       kW, kH);
}

// An error from loading `path` (rendering it with `c`), "" when it rendered.
inline std::string renderError(const std::string& path, const Config& c) {
    try {
        render(path, c, 2);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}


// A wall at z = 5 in front of the camera at the origin, lit by a point light
// beside the camera (smooth shading), with a sphere in front of it at z = 3;
// `lens` is the camera's lens parameters (empty: a pinhole).
inline std::string lensScene(const std::string& lens, bool sphere = true, const std::string& env = "") {
    return "Camera \"perspective\" \"float fov\" [40] " + lens + "\n" + film() + "WorldBegin\n" + env +
           "LightSource \"point\" \"rgb I\" [30 30 30] \"point3 from\" [0.5 0.5 0]\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-9 -9 5  9 -9 5  9 9 5  -9 9 5] \"integer indices\" [0 1 2  0 2 3]\n" +
           (sphere ? "Translate 0.4 0.2 3\nShape \"sphere\" \"float radius\" [0.3]\n" : "");
}

// A lit wall and a sphere at `sphere` (transform directives before its Shape).
inline std::string motionScene(const std::string& shutter, const std::string& sphere) {
    return "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [40] " + shutter + "\n" + film() +
           "WorldBegin\nLightSource \"point\" \"rgb I\" [30 30 30] \"point3 from\" [1 1 -5]\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-9 -9 2  9 -9 2  9 9 2  -9 9 2] \"integer indices\" [0 1 2  0 2 3]\n"
           "AttributeBegin\n" + sphere + "\nShape \"sphere\" \"float radius\" [0.6]\nAttributeEnd\n";
}

}  // namespace kdar::test::scene_extremes

using namespace kdar::test::scene_extremes;
