// scene_extremes_test.cpp — scenes and cameras at the edges of what kdar
// accepts (issue 12, "Geometry and camera"; docs/limits.md, "Scene numbers and
// geometry"; ctest label "extremes"): degenerate and needle triangles,
// coordinates at 1e20 and 1e-20, a camera inside a closed object, focal
// distances at a surface and at 1e30, lens radii of 1e-9 and 1e18, a shutter
// of length zero and a motion of a million units. Every case renders small
// through both CPU tracers (Embree, shared) and both the kd-tree and the random
// sampler, and is checked against an expectation of its own: a closed form, the
// render of an equivalent plain scene, or an error naming file:line.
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

namespace {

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

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string writeScene(const TempDir& dir, const std::string& name, const std::string& text) {
    const std::string path = dir.file(name);
    std::ofstream(path) << text;
    return path;
}

// The render of `path` on the CPU, kW x kH unless the scene is rendered larger.
RenderOutcome render(const std::string& path, const Config& c, int spp = 8, int W = kW, int H = kH) {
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
void expectClean(const RenderOutcome& o, const std::string& what) {
    EXPECT_EQ(o.result.stats.get("nonfinite"), 0.0) << what;
    for (size_t i = 0; i < o.result.image.rgb.size(); ++i)
        ASSERT_TRUE(std::isfinite(o.result.image.rgb[i])) << what << " value " << i;
}

float red(const Image& img, int x, int y) { return img.rgb[(size_t(y) * img.width + x) * 3]; }

double meanRed(const Image& img) {
    double s = 0.0;
    for (size_t p = 0; p < img.pixelCount(); ++p) s += img.rgb[p * 3];
    return s / double(img.pixelCount());
}

// Largest |a - b| / (|b| + floor) over every channel.
double maxRelDiff(const Image& a, const Image& b, double floor) {
    double m = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i)
        m = std::max(m, std::fabs(double(a.rgb[i]) - b.rgb[i]) / (std::fabs(double(b.rgb[i])) + floor));
    return m;
}

double maxValue(const Image& a) {
    double m = 0.0;
    for (float v : a.rgb) m = std::max(m, double(v));
    return m;
}

std::string film() {
    return fmt::format("Film \"rgb\" \"integer xresolution\" [{}] \"integer yresolution\" [{}] \"string filename\" [\"x.exr\"]\n",
                       kW, kH);
}

// An error from loading `path` (rendering it with `c`), "" when it rendered.
std::string renderError(const std::string& path, const Config& c) {
    try {
        render(path, c, 2);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

// ---------------------------------------------------------------------------
// Degenerate and needle triangles

namespace {

// A lit wall at z = 1 (two triangles). `extraP` / `extraIdx` append vertices
// (numbered from 4) and triangles to the same mesh.
std::string wallScene(const std::string& extraP, const std::string& extraIdx) {
    return "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [40]\n" + film() +
           "WorldBegin\n"
           "LightSource \"point\" \"rgb I\" [20 20 20] \"point3 from\" [1 2 -4]\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-4 -4 1  4 -4 1  4 4 1  -4 4 1 " +
           extraP + "] \"integer indices\" [0 1 2  0 2 3 " + extraIdx + "]\n";
}

// Zero-area triangles of every kind, in the view and between the light and
// the wall: all three indices the same, two the same, three distinct but equal
// vertices, three distinct collinear vertices; and a needle 1e3 long and 1e-7
// wide at its base, across the view (narrower than 1e-6 of a pixel: no sample
// is expected to land on it).
const char* kDegenerateP =
    "0 0 0  1 1 0  "                        // 4, 5
    "0.2 0.2 -2  0.2 0.2 -2  0.2 0.2 -2  "  // 6, 7, 8: one point three times
    "-1 -0.5 -1  0 0 -1  1 0.5 -1  "        // 9, 10, 11: collinear
    "0.5 1 -3  0.75 1.5 -3.5  1 2 -4  "     // 12, 13, 14: collinear, exactly in float, ending at the light
    "-500 0.3 -0.5  500 0.3 -0.5  -500 0.3000001 -0.5";  // 15, 16, 17: a needle
const char* kDegenerateIdx = "4 4 4  4 4 5  5 4 4  6 7 8  9 10 11  11 9 10  12 13 14  15 16 17";

}  // namespace

// Degenerate triangles are never hit, by camera or shadow rays: the image is
// the image of the wall alone, value for value. (The shared tracer hit the
// collinear 12 13 14, whose Moller-Trumbore det was rounding noise, not 0, for
// shadow rays along its line: 12 % off in a pixel. Zero-area triangles are now
// stored with zero edges: tracer/gpu_scene.cpp.)
TEST(SceneExtremes, DegenerateTrianglesChangeNothing) {
    TempDir dir("kdar-scene-extremes");
    const std::string plain = writeScene(dir, "plain.pbrt", wallScene("", ""));
    const std::string degen = writeScene(dir, "degen.pbrt", wallScene(kDegenerateP, kDegenerateIdx));
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(plain, c), b = render(degen, c);
        expectClean(b, c.name);
        EXPECT_GT(meanRed(a.result.image), 0.01) << c.name << ": the wall is lit";
        EXPECT_EQ(b.triangles, 10u);
        EXPECT_LE(maxRelDiff(b.result.image, a.result.image, 1e-6), 1e-6) << c.name;
    }
}

namespace {

// A floor at y = -1 lit by a quad area light at y = 2 facing down; `lightP` /
// `lightIdx` append vertices (from 4) and triangles to the light's mesh, and
// `pointLight` adds a point light.
std::string areaLightScene(const std::string& lightP, const std::string& lightIdx, bool pointLight = false) {
    return "LookAt 0 1 -5  0 -1 0  0 1 0\nCamera \"perspective\" \"float fov\" [45]\n" + film() +
           "WorldBegin\n" +
           (pointLight ? "LightSource \"point\" \"rgb I\" [8 8 8] \"point3 from\" [0 3 -2]\n" : "") +
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-6 -1 -6  6 -1 -6  6 -1 8  -6 -1 8] \"integer indices\" [0 1 2  0 2 3]\n"
           "AttributeBegin\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-1 2 -1  1 2 -1  1 2 1  -1 2 1 " +
           lightP + "] \"integer indices\" [0 1 2  0 2 3 " + lightIdx + "]\nAttributeEnd\n";
}

}  // namespace

// An area light's triangles are chosen by area: a degenerate triangle in the
// light's mesh (area 0) is never chosen, and the light's image is that of the
// quad alone. A light of degenerate triangles only has no area and emits
// nothing: the image is that of the scene without it (lit by a point light).
TEST(SceneExtremes, DegenerateTrianglesInAnAreaLight) {
    TempDir dir("kdar-scene-extremes");
    const std::string quad = writeScene(dir, "quad.pbrt", areaLightScene("", ""));
    const std::string degen =
        writeScene(dir, "degen.pbrt", areaLightScene("0 2 0  0.5 2 0  1 2 0", "4 4 4  4 5 6  5 4 4  1 1 2"));
    // The light's mesh reduced to degenerate triangles (all on vertices 4..6, collinear).
    std::string none = areaLightScene("0 2 0  0.5 2 0  1 2 0", "4 4 4  4 5 6  5 4 4", true);
    none.replace(none.find("[0 1 2  0 2 3 "), 14, "[");
    const std::string noneFile = writeScene(dir, "none.pbrt", none);
    const std::string pointOnly = writeScene(
        dir, "point.pbrt",
        areaLightScene("", "", true).substr(0, areaLightScene("", "", true).find("AttributeBegin")));
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(quad, c), b = render(degen, c);
        expectClean(b, c.name);
        ASSERT_GT(meanRed(a.result.image), 0.05) << c.name << ": the floor is lit";
        EXPECT_EQ(b.result.image.rgb, a.result.image.rgb) << c.name;
        const RenderOutcome n = render(noneFile, c), p = render(pointOnly, c);
        expectClean(n, c.name);
        EXPECT_EQ(n.space.D(), 4) << "an area light, if one of no area";
        ASSERT_GT(meanRed(p.result.image), 0.01) << c.name;
        // The random sampler's x, y do not depend on D: the same image. The
        // kd-tree places its samples by D: the same within its noise.
        if (c.sampler == SamplerKind::Random) {
            EXPECT_EQ(n.result.image.rgb, p.result.image.rgb) << c.name;
        }
        EXPECT_NEAR(meanRed(n.result.image), meanRed(p.result.image), 0.02 * meanRed(p.result.image)) << c.name;
    }
}

// A needle 1e-7 wide at its base and 1e3 long, an emitter seen from 2e-7 away:
// the camera's view at its base spans x in +-1e-7 (fov 2 atan 0.375, 16 x 12),
// and the needle covers a band of it that ends half way through columns 3 and
// 11. Columns wholly inside the band are the emission, wholly outside black,
// and the image mean is the band's share of the view.
TEST(SceneExtremes, NeedleTriangleCoversItsBand) {
    TempDir dir("kdar-scene-extremes");
    const double halfWidth = 0.5e-7 * (1.0 - 1.0 / 1000.0);    // at y = 1
    const double camX = 0.5e-7 + 0.0625e-7;                     // half a column right of the needle's axis
    const double lo = (0.5e-7 - halfWidth - camX) / 1e-7, hi = (0.5e-7 + halfWidth - camX) / 1e-7;  // in [-1, 1]
    const double fov = 2.0 * std::atan(0.375) * 180.0 / kPi;
    const std::string scene = writeScene(
        dir, "needle.pbrt",
        fmt::format("LookAt {:.9g} 1 -2e-7  {:.9g} 1 0  0 1 0\nCamera \"perspective\" \"float fov\" [{:.9g}]\n", camX,
                    camX, fov) +
            film() +
            "WorldBegin\nAreaLightSource \"diffuse\" \"rgb L\" [2 2 2] \"bool twosided\" true\n"
            "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1e-7 0 0  5e-8 1000 0] \"integer indices\" [0 1 2]\n");
    double meanCover = 0.0;
    std::vector<double> cover(kW);
    for (int c = 0; c < kW; ++c) {
        const double a = -1.0 + c / 8.0, b = a + 1.0 / 8.0;
        cover[c] = std::max(0.0, std::min(b, hi) - std::max(a, lo)) * 8.0;
        meanCover += cover[c] / kW;
    }
    ASSERT_NEAR(cover[3], 0.5, 0.01);
    ASSERT_NEAR(cover[11], 0.5, 0.01);
    for (const Config& c : kConfigs) {
        const RenderOutcome o = render(scene, c);
        expectClean(o, c.name);
        const Image& img = o.result.image;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                if (cover[x] == 1.0) {
                    EXPECT_NEAR(red(img, x, y), 2.0f, 1e-5f) << c.name << " pixel " << x << "," << y;
                } else if (cover[x] == 0.0) {
                    EXPECT_EQ(red(img, x, y), 0.0f) << c.name << " pixel " << x << "," << y;
                }
            }
        EXPECT_NEAR(meanRed(img) / 2.0, meanCover, 0.02) << c.name;
    }
}

// ---------------------------------------------------------------------------
// A camera inside a closed object

// Inside a diffuse sphere of radius r with a point light of intensity I at its
// centre, every surface point faces the light at distance r: the radiance is
// R I / (pi r^2) everywhere, wherever the camera is and wherever it looks.
TEST(SceneExtremes, CameraInsideASphereSeesItsClosedFormRadiance) {
    TempDir dir("kdar-scene-extremes");
    const double R = 0.6, I = 5.0, r = 2.0, expect = R * I / (kPi * r * r);
    for (const char* look : {"LookAt 0 0 0  0 0 1  0 1 0", "LookAt 0.3 -0.2 0.5  1 1 -1  0 1 0",
                             "LookAt 1.9 0 0  2 0 0  0 1 0"}) {
        const std::string scene = writeScene(
            dir, "sphere.pbrt",
            std::string(look) + "\nCamera \"perspective\" \"float fov\" [70]\n" + film() +
                "WorldBegin\nLightSource \"point\" \"rgb I\" [5 5 5]\n"
                "Material \"diffuse\" \"rgb reflectance\" [0.6 0.6 0.6]\nShape \"sphere\" \"float radius\" [2]\n");
        for (const Config& c : kConfigs) {
            const RenderOutcome o = render(scene, c);
            expectClean(o, c.name);
            for (float v : o.result.image.rgb) ASSERT_NEAR(v / expect, 1.0, 1e-4) << c.name << " " << look;
        }
    }
}

namespace {

// Radiance at the first hit of the ray from `o` along unit `d` inside the box
// [-h, h]^3 lit by a point light of intensity I at its centre: R/pi I cos / d^2.
double boxRadiance(const double o[3], const double d[3], double h, double R, double I) {
    double t = 1e300;
    int axis = 0;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) continue;
        const double tk = ((d[k] > 0 ? h : -h) - o[k]) / d[k];
        if (tk < t) t = tk, axis = k;
    }
    double p[3], d2 = 0.0;
    for (int k = 0; k < 3; ++k) p[k] = o[k] + t * d[k], d2 += p[k] * p[k];
    const double cosine = std::fabs(p[axis]) / std::sqrt(d2);
    return R / kPi * I * cosine / d2;
}

}  // namespace

// Inside a closed box of 12 triangles with the light at its centre, looking at
// a corner: each pixel is the closed-form radiance integrated over the pixel
// (64 x 64 points in double).
TEST(SceneExtremes, CameraInsideABoxSeesItsClosedFormRadiance) {
    TempDir dir("kdar-scene-extremes");
    const double h = 1.5, R = 0.7, I = 4.0, fovY = 60.0;
    const double eye[3] = {-0.4, 0.2, -0.3}, at[3] = {1.5, 1.2, 1.5};
    const std::string scene = writeScene(
        dir, "box.pbrt",
        fmt::format("LookAt {} {} {}  {} {} {}  0 1 0\nCamera \"perspective\" \"float fov\" [{}]\n", eye[0], eye[1],
                    eye[2], at[0], at[1], at[2], fovY) +
            film() +
            "WorldBegin\nLightSource \"point\" \"rgb I\" [4 4 4]\n"
            "Material \"diffuse\" \"rgb reflectance\" [0.7 0.7 0.7]\nScale 1.5 1.5 1.5\n"
            "Shape \"trianglemesh\" \"point3 P\" [-1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1  -1 -1 1  1 -1 1  1 1 1  -1 1 1]\n"
            "  \"integer indices\" [0 1 2  0 2 3  4 6 5  4 7 6  0 4 5  0 5 1  3 2 6  3 6 7  0 3 7  0 7 4  1 5 6  1 6 2]\n");
    // The camera frame as pbrt's LookAt builds it (left-handed: right = up x dir).
    double dir3[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
    const double dl = std::sqrt(dir3[0] * dir3[0] + dir3[1] * dir3[1] + dir3[2] * dir3[2]);
    for (double& v : dir3) v /= dl;
    double right[3] = {dir3[2], 0.0, -dir3[0]};  // (0,1,0) x dir
    const double rl = std::sqrt(right[0] * right[0] + right[2] * right[2]);
    for (double& v : right) v /= rl;
    const double up[3] = {dir3[1] * right[2] - dir3[2] * right[1], dir3[2] * right[0] - dir3[0] * right[2],
                          dir3[0] * right[1] - dir3[1] * right[0]};
    const double tanHalf = std::tan(fovY / 2.0 * kPi / 180.0), aspect = double(kW) / kH;
    std::vector<double> expect(size_t(kW) * kH);
    const int n = 64;
    for (int py = 0; py < kH; ++py)
        for (int px = 0; px < kW; ++px) {
            double sum = 0.0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const double sx = (px + (i + 0.5) / n) / kW, sy = (py + (j + 0.5) / n) / kH;
                    const double xs = (2.0 * sx - 1.0) * aspect * tanHalf, ys = (1.0 - 2.0 * sy) * tanHalf;
                    double d[3];
                    double len = 0.0;
                    for (int k = 0; k < 3; ++k) d[k] = xs * right[k] + ys * up[k] + dir3[k], len += d[k] * d[k];
                    for (double& v : d) v /= std::sqrt(len);
                    sum += boxRadiance(eye, d, h, R, I);
                }
            expect[size_t(py) * kW + px] = sum / (n * n);
        }
    double expectMean = 0.0;
    for (double e : expect) expectMean += e / expect.size();
    for (const Config& c : kConfigs) {
        const RenderOutcome o = render(scene, c, 64);
        expectClean(o, c.name);
        const Image& img = o.result.image;
        double worst = 0.0;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                worst = std::max(worst, std::fabs(red(img, x, y) / expect[size_t(y) * kW + x] - 1.0));
        EXPECT_LT(worst, 0.04) << c.name << ": the worst pixel, relative (64 samples of a radiance varying 2x in a pixel)";
        EXPECT_NEAR(meanRed(img) / expectMean, 1.0, 0.005) << c.name;
    }
}

// ---------------------------------------------------------------------------
// Focal distance and lens radius

namespace {

// A wall at z = 5 in front of the camera at the origin, lit by a point light
// beside the camera (smooth shading), with a sphere in front of it at z = 3;
// `lens` is the camera's lens parameters (empty: a pinhole).
std::string lensScene(const std::string& lens, bool sphere = true, const std::string& env = "") {
    return "Camera \"perspective\" \"float fov\" [40] " + lens + "\n" + film() + "WorldBegin\n" + env +
           "LightSource \"point\" \"rgb I\" [30 30 30] \"point3 from\" [0.5 0.5 0]\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-9 -9 5  9 -9 5  9 9 5  -9 9 5] \"integer indices\" [0 1 2  0 2 3]\n" +
           (sphere ? "Translate 0.4 0.2 3\nShape \"sphere\" \"float radius\" [0.3]\n" : "");
}

}  // namespace

// Focused on the wall (focaldistance = its depth 5): every lens ray of a pixel
// point meets the wall where the pinhole ray does, so with the random sampler
// (whose x, y do not depend on the lens dimensions) the image of the wall is
// the pinhole image; the kd-tree's (samples placed by D) is within its noise.
TEST(SceneExtremes, FocusOnASurfaceIsThePinholeImageThere) {
    TempDir dir("kdar-scene-extremes");
    const std::string pin = writeScene(dir, "pin.pbrt", lensScene("", false));
    const std::string dof =
        writeScene(dir, "dof.pbrt", lensScene("\"float lensradius\" [0.5] \"float focaldistance\" [5]", false));
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(pin, c), b = render(dof, c);
        expectClean(b, c.name);
        EXPECT_EQ(b.space.D(), 4);
        const double tol = c.sampler == SamplerKind::Random ? 1e-5 : 0.03;
        EXPECT_LE(maxRelDiff(b.result.image, a.result.image, 0.0), tol) << c.name;
    }
}

// focaldistance must be > 0 (pbrt-v4 divides by it): 0 and negative values
// are refused at the value, file:line:column, exit 1 and no image.
TEST(SceneExtremes, FocalDistanceZeroOrNegativeIsRefusedAtTheValue) {
    TempDir dir("kdar-scene-extremes");
    for (const char* f : {"0", "-1", "-0"}) {
        const std::string scene = writeScene(
            dir, "bad.pbrt", "# focal\nCamera \"perspective\" \"float lensradius\" 0.1 \"float focaldistance\" " +
                                 std::string(f) + "\nWorldBegin\nShape \"sphere\"\n");
        const CliRun r = kdar::test::runKdar("render " + scene + " --device cpu --res 8x6 --spp 1 -o " + dir.file("o.exr"));
        EXPECT_EQ(r.exitCode, 1) << r.output;
        EXPECT_TRUE(contains(r.output, "bad.pbrt:2:")) << r.output;
        EXPECT_TRUE(contains(r.output, "focaldistance must be > 0")) << r.output;
        EXPECT_FALSE(fs::exists(dir.file("o.exr")));
    }
}

// Focused at 1e30 (and at the largest float): as good as at infinity. Every
// lens ray runs parallel to its pixel's pinhole ray, so the image is that of
// focus at 1e10 (already infinity to float precision), and finite. Before the
// fix the direction to the focal point overflowed (|focus|^2 > FLT_MAX) and
// became the zero vector: every camera ray missed, the image was black.
TEST(SceneExtremes, HugeFocalDistancesFocusAtInfinity) {
    TempDir dir("kdar-scene-extremes");
    const std::string ref =
        writeScene(dir, "ref.pbrt", lensScene("\"float lensradius\" [0.05] \"float focaldistance\" [1e10]"));
    for (const char* f : {"1e20", "1e30", "3.4e38"}) {
        const std::string far =
            writeScene(dir, "far.pbrt", lensScene(std::string("\"float lensradius\" [0.05] \"float focaldistance\" [") + f + "]"));
        for (const Config& c : kConfigs) {
            const RenderOutcome a = render(ref, c), b = render(far, c);
            expectClean(b, c.name);
            ASSERT_GT(meanRed(a.result.image), 0.1) << c.name;
            EXPECT_LE(maxRelDiff(b.result.image, a.result.image, 1e-3), 1e-4) << c.name << " focal " << f;
        }
    }
}

// A lens of radius 1e-9 is a pinhole to float precision: the random sampler's
// image (x, y independent of D) is the pinhole image within 1e-5; the kd-tree's,
// within its noise.
TEST(SceneExtremes, TinyLensIsThePinhole) {
    TempDir dir("kdar-scene-extremes");
    const std::string pin = writeScene(dir, "pin.pbrt", lensScene(""));
    const std::string tiny = writeScene(dir, "tiny.pbrt", lensScene("\"float lensradius\" [1e-9] \"float focaldistance\" [3]"));
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(pin, c), b = render(tiny, c);
        expectClean(b, c.name);
        EXPECT_EQ(b.space.D(), 4);
        if (c.sampler == SamplerKind::Random) {
            EXPECT_LE(maxRelDiff(b.result.image, a.result.image, 1e-3), 1e-5) << c.name;
        } else {
            EXPECT_NEAR(meanRed(b.result.image) / meanRed(a.result.image), 1.0, 0.02) << c.name;
        }
    }
}

// The largest lens radius, 1e18 (docs/limits.md): the lens is so wide that no
// lens ray from 1e18 away comes near the objects (a chance of ~1e-34 per ray),
// so every ray sees the environment: the image is its radiance exactly, at the
// default focus and at 1e30. Beyond 1e18 it is refused.
TEST(SceneExtremes, LargestLensRadiusSeesTheEnvironment) {
    TempDir dir("kdar-scene-extremes");
    const std::string env = "LightSource \"infinite\" \"rgb L\" [0.25 0.5 1]\n";
    for (const char* f : {"1e6", "1e30"}) {
        const std::string scene = writeScene(
            dir, "wide.pbrt", lensScene(std::string("\"float lensradius\" [1e18] \"float focaldistance\" [") + f + "]", true, env));
        for (const Config& c : kConfigs) {
            const RenderOutcome o = render(scene, c);
            expectClean(o, c.name);
            for (size_t p = 0; p < o.result.image.pixelCount(); ++p) {
                ASSERT_FLOAT_EQ(o.result.image.rgb[3 * p], 0.25f) << c.name << " focal " << f;
                ASSERT_FLOAT_EQ(o.result.image.rgb[3 * p + 2], 1.0f) << c.name << " focal " << f;
            }
        }
    }
    const std::string beyond = writeScene(dir, "beyond.pbrt", lensScene("\"float lensradius\" [2e18]", true, env));
    const std::string err = renderError(beyond, kConfigs[0]);
    EXPECT_TRUE(contains(err, "beyond.pbrt:1:")) << err;
    EXPECT_TRUE(contains(err, "lensradius must be <= 1e18")) << err;
}

// ---------------------------------------------------------------------------
// Shutter and motion

namespace {

// A lit wall and a sphere at `sphere` (transform directives before its Shape).
std::string motionScene(const std::string& shutter, const std::string& sphere) {
    return "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [40] " + shutter + "\n" + film() +
           "WorldBegin\nLightSource \"point\" \"rgb I\" [30 30 30] \"point3 from\" [1 1 -5]\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
           "Shape \"trianglemesh\" \"point3 P\" [-9 -9 2  9 -9 2  9 9 2  -9 9 2] \"integer indices\" [0 1 2  0 2 3]\n"
           "AttributeBegin\n" + sphere + "\nShape \"sphere\" \"float radius\" [0.6]\nAttributeEnd\n";
}

}  // namespace

// shutteropen == shutterclose: an instant. Nothing moves during it, so there is
// no t dimension, and the image is the static scene with the sphere where its
// motion puts it at that instant (0.25 of the way from x = -1 to x = 1).
TEST(SceneExtremes, ZeroLengthShutterIsTheStaticSceneAtThatInstant) {
    TempDir dir("kdar-scene-extremes");
    const std::string moving = writeScene(
        dir, "moving.pbrt",
        motionScene("\"float shutteropen\" [0.25] \"float shutterclose\" [0.25]",
                    "ActiveTransform StartTime\nTranslate -1 0 0\nActiveTransform EndTime\nTranslate 1 0 0\n"
                    "ActiveTransform All"));
    const std::string still = writeScene(dir, "still.pbrt", motionScene("", "Translate -0.5 0 0"));
    EXPECT_EQ(deriveRenderSpace(loadScene(moving)).D(), 2);
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(still, c), b = render(moving, c);
        expectClean(b, c.name);
        EXPECT_EQ(b.space.D(), 2);
        EXPECT_LE(maxRelDiff(b.result.image, a.result.image, 1e-3), 1e-4) << c.name;
    }
}

// A sphere crossing the view on a path of 1e6 units (x from -5e5 to 5e5 over
// the shutter) is in front of the wall for ~1e-5 of it: the image is the wall's
// within the few samples that may see it, and finite (screen speeds of 1e6
// pixels per shutter).
TEST(SceneExtremes, AMotionOfAMillionUnitsSmearsTheObjectAway) {
    TempDir dir("kdar-scene-extremes");
    const std::string moving = writeScene(
        dir, "moving.pbrt",
        motionScene("", "ActiveTransform StartTime\nTranslate -5e5 0 0\nActiveTransform EndTime\nTranslate 5e5 0 0\n"
                        "ActiveTransform All"));
    const std::string wall = writeScene(dir, "wall.pbrt", motionScene("", "Translate 0 0 -1e3"));  // behind the camera
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(wall, c), b = render(moving, c);
        expectClean(b, c.name);
        EXPECT_EQ(b.space.D(), 3);
        EXPECT_NEAR(meanRed(b.result.image) / meanRed(a.result.image), 1.0, 0.01) << c.name;
    }
}

// An emitting quad 1e6 wide sweeping 1e6 units across the view: pixel column
// x (world x at the quad's depth) is covered for 1 - |x|/1e6 of the shutter,
// so every pixel is the emission to within 1e-5 of it.
TEST(SceneExtremes, AMillionUnitSweepOfAnEmitterHasItsClosedFormCoverage) {
    TempDir dir("kdar-scene-extremes");
    const std::string scene = writeScene(
        dir, "sweep.pbrt",
        "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [40]\n" + film() +
            "WorldBegin\nAttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3] \"bool twosided\" true\n"
            "ActiveTransform EndTime\nTranslate 1e6 0 0\nActiveTransform All\n"
            "Shape \"trianglemesh\" \"point3 P\" [-1e6 -9 0  0 -9 0  0 9 0  -1e6 9 0] \"integer indices\" [0 1 2  0 2 3]\n"
            "AttributeEnd\n");
    for (const Config& c : kConfigs) {
        const RenderOutcome o = render(scene, c);
        expectClean(o, c.name);
        EXPECT_EQ(o.space.D(), 5);  // x y t and the emitter's ls lt
        for (size_t p = 0; p < o.result.image.pixelCount(); ++p)
            ASSERT_NEAR(o.result.image.rgb[3 * p], 3.0f, 3.0f / 8.0f) << c.name << ": pixel " << p;
        EXPECT_NEAR(meanRed(o.result.image), 3.0, 3e-3) << c.name;
    }
}

// ---------------------------------------------------------------------------
// Coordinates: the whole scene scaled

namespace {

// A sphere on a floor, casting a shadow, a small triangle, a point light and
// the camera, every length multiplied by s (and the light's intensity by s^2,
// so that the radiance stays the same): in the numbers themselves, or
// (byTransform) by a "Scale s s s" over the world block.
std::string scaledScene(double s, bool byTransform = false) {
    const double g = byTransform ? 1.0 : s;  // the factor written into the geometry
    auto v = [g](double x) { return fmt::format("{:.9g}", x * g); };
    auto c = [s](double x) { return fmt::format("{:.9g}", x * s); };
    return fmt::format("LookAt {} {} {}  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [40]\n", c(0), c(2), c(-5)) +
           film() + "WorldBegin\n" + (byTransform ? fmt::format("Scale {0:.9g} {0:.9g} {0:.9g}\n", s) : "") +
           fmt::format("LightSource \"point\" \"rgb I\" [{0} {0} {0}] \"point3 from\" [{1} {2} {3}]\n",
                       fmt::format("{:.9g}", 20.0 * s * s), v(1), v(4), v(-1)) +
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n" +
           fmt::format("Shape \"trianglemesh\" \"point3 P\" [{0} {1} {0}  {2} {1} {0}  {2} {1} {2}  {0} {1} {2}] "
                       "\"integer indices\" [0 1 2  0 2 3]\n",
                       v(-6), v(-1), v(6)) +
           fmt::format("AttributeBegin\nTranslate {} {} {}\nShape \"sphere\" \"float radius\" [{}]\nAttributeEnd\n",
                       v(0.3), v(-0.4), v(0.2), v(0.6)) +
           fmt::format("Shape \"trianglemesh\" \"point3 P\" [{} {} {}  {} {} {}  {} {} {}]\n", v(-1.5), v(-1), v(-1),
                       v(-0.8), v(0.5), v(-1), v(-0.5), v(-1), v(-0.6));
}

}  // namespace

// Pixels of `a` that differ from `b` by more than `tol` of b's largest value.
int pixelsApart(const Image& a, const Image& b, double tol) {
    const double m = maxValue(b);
    int n = 0;
    for (size_t p = 0; p < a.pixelCount(); ++p)
        for (int k = 0; k < 3; ++k)
            if (std::fabs(double(a.rgb[3 * p + k]) - b.rgb[3 * p + k]) > tol * m) {
                ++n;
                break;
            }
    return n;
}

// The image of a scene does not depend on its unit of length: scaled by s
// from 1e-12 to 1e11 in its numbers, and from 1e-11 to 1e12 by a Scale
// transform, it is the image of the unit scene.
// Before the fixes, normals and shadow rays squared lengths into denormals or
// overflow (scale 1e-12: black; 1e10 and up: a black floor) and the shadow-ray
// offset 1e-4 was absolute (scale 1e-3 and below: contact shadows lost).
TEST(SceneExtremes, ScaledScenesRenderLikeTheUnitScene) {
    TempDir dir("kdar-scene-extremes");
    const std::string unit = writeScene(dir, "unit.pbrt", scaledScene(1.0));
    struct Scaled {
        double s;
        bool byTransform;
    };
    const Scaled scales[] = {{1e-12, false}, {1e-9, false}, {1e-5, false}, {1e-3, false}, {1e5, false},
                             {1e10, false},  {1e11, false}, {1e-11, true}, {1e12, true}};
    for (const Config& c : kConfigs) {
        const RenderOutcome a = render(unit, c);
        for (const Scaled& sc : scales) {
            const std::string what = fmt::format("{} scale {:g}{}", c.name, sc.s, sc.byTransform ? " (Scale)" : "");
            const std::string scene = writeScene(dir, "scaled.pbrt", scaledScene(sc.s, sc.byTransform));
            RenderOutcome b;
            try {
                b = render(scene, c);
            } catch (const Error& e) {
                ADD_FAILURE() << what << ": " << e.what();
                continue;
            }
            expectClean(b, what);
            EXPECT_NEAR(meanRed(b.result.image) / meanRed(a.result.image), 1.0, 0.005) << what;
            // The random sampler's samples lie where the unit scene's do: the
            // same image. The kd-tree's follow the values' rounding: within its noise.
            if (c.sampler == SamplerKind::Random) {
                EXPECT_LE(pixelsApart(b.result.image, a.result.image, 1e-3), 2) << what;
            }
        }
    }
}

// Beyond the ranges (limits.h, docs/limits.md), the scene is refused at the
// directive, naming file:line, and the CLI exits 1 without an image. Before,
// coordinates at 1e20 rendered nothing (Embree's tracer stopped at the first
// ray with a message naming no place; the shared tracer rendered black).
TEST(SceneExtremes, CoordinatesBeyondTheRangeAreRefusedAtTheDirective) {
    TempDir dir("kdar-scene-extremes");
    const std::string head = "Camera \"perspective\"\n" + film() + "WorldBegin\n";  // lines 1-3
    struct Case {
        std::string text;
        std::string where, says;
    };
    const Case cases[] = {
        {head + "Translate 1e20 0 0\nShape \"sphere\"\n", ":5:1:", "reaches the world coordinate 1e+20"},
        {head + "Shape \"sphere\" \"float radius\" 2e18\n", ":4:1:", "reaches the world coordinate 2e+18"},
        {head + "ActiveTransform EndTime\nTranslate 0 0 1e20\nActiveTransform All\nShape \"sphere\"\n", ":7:1:",
         "at the end time"},
        {head + "Scale 1e9 1e9 1e9\nShape \"sphere\" \"float radius\" 1e10\n", ":5:1:", "up to 1e18"},
        {head + "LightSource \"point\" \"point3 from\" [0 1e20 0]\n", ":4:", "light's position reaches"},
        {"LookAt 0 0 -1e20  0 0 0  0 1 0\n" + head, ":2:1:", "camera's lens reaches the world coordinate 1e+20"},
        {"Translate 9e17 0 0\nCamera \"perspective\" \"float lensradius\" 2e17\n" + film() + "WorldBegin\n", ":2:1:",
         "position plus lensradius"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [0 0 0  2e12 0 0  0 1 0]\n", ":4:1:", "mesh coordinates up to 1e12"},
        {head + "Shape \"sphere\" \"float radius\" 1e-20\n", ":4:1:", "is 2e-20 across"},
        {head + "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1e-13 0 0  0 1e-13 0]\n", ":4:1:", "from 1e-12 across"},
        {scaledScene(1e20), ":2:1:", "camera's lens reaches"},
        {scaledScene(1e-20), ":7:1:", "is 1.2e-19 across"},
        {head + "Scale 1e13 1e13 1e13\nShape \"sphere\"\n", ":5:1:", "determinant 1e+39 overflows single precision"},
        {scaledScene(1e17, true), ":8:1:", "overflows single precision"},
    };
    for (const Case& k : cases) {
        const std::string path = writeScene(dir, "far.pbrt", k.text);
        const std::string err = renderError(path, kConfigs[2]);
        EXPECT_TRUE(contains(err, "far.pbrt" + k.where)) << err << "\n" << k.text;
        EXPECT_TRUE(contains(err, k.says)) << err;
    }
    // The CLI: the message, exit 1, no image, for both tracers.
    const std::string path = writeScene(dir, "far.pbrt", cases[0].text);
    for (const char* tracer : {"embree", "shared"}) {
        const CliRun r = kdar::test::runKdar("render " + path + " --device cpu --tracer " + tracer + " -o " + dir.file("o.exr"));
        EXPECT_EQ(r.exitCode, 1) << r.output;
        EXPECT_TRUE(contains(r.output, "kdar: error: " + path + ":5:1: Shape \"sphere\"")) << r.output;
        EXPECT_FALSE(fs::exists(dir.file("o.exr")));
    }
    // At the edges themselves: accepted.
    for (const std::string& ok :
         {head + "Translate 9e17 0 0\nShape \"sphere\" \"float radius\" 5e16\n",
          head + "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1e12 0 0  0 1 0]\n",
          head + "Shape \"sphere\" \"float radius\" 5e-13\n",
          head + "Shape \"trianglemesh\" \"point3 P\" [0 0 0  0 0 0  0 0 0]\n",  // a point: never hit
          "Camera \"perspective\" \"float lensradius\" 1e18\n" + film() + "WorldBegin\n"}) {
        try {
            parseSceneString(ok, "ok.pbrt");
        } catch (const Error& e) {
            ADD_FAILURE() << e.what() << "\n" << ok;
        }
    }
}

// ---------------------------------------------------------------------------
// The Vulkan path (lavapipe)

// The extremes whose shading changed here (the robust normalize and length,
// unit shadow rays, the scene-relative shadow offset, zero-area triangles) stay
// bit-identical between the C++ reference and the shaders: `kdar crosscheck`
// on lavapipe, stage by stage, for a focal distance of 1e30, the camera inside
// a sphere, degenerate triangles, a 1e6-unit sweep and a scene 1e-9 across.
TEST(SceneExtremes, LavapipeCrosscheckStaysBitIdentical) {
    TempDir dir("kdar-scene-extremes");
    const std::string scenes[] = {
        lensScene("\"float lensradius\" [0.05] \"float focaldistance\" [1e30]"),
        "LookAt 0.3 -0.2 0.5  1 1 -1  0 1 0\nCamera \"perspective\" \"float fov\" [70]\n" + film() +
            "WorldBegin\nLightSource \"point\" \"rgb I\" [5 5 5]\nShape \"sphere\" \"float radius\" [2]\n",
        wallScene(kDegenerateP, kDegenerateIdx),
        motionScene("", "ActiveTransform StartTime\nTranslate -5e5 0 0\nActiveTransform EndTime\nTranslate 5e5 0 0\n"
                        "ActiveTransform All"),
        scaledScene(1e-9),
    };
    for (const std::string& text : scenes) {
        const std::string path = writeScene(dir, "x.pbrt", text);
        const CliRun r = kdar::test::runKdar("crosscheck " + path + " --res 16x12 --spp 2 --device lavapipe");
        if (contains(r.output, "no Vulkan") || contains(r.output, "no lavapipe"))
            GTEST_SKIP() << "no lavapipe device: " << r.output;
        EXPECT_EQ(r.exitCode, 0) << r.output << "\n" << text;
        for (const char* stage : {"trace:  bit-identical", "stage1: bit-identical", "waves:  bit-identical",
                                  "image:  bit-identical"})
            EXPECT_TRUE(contains(r.output, stage)) << stage << "\n" << r.output << "\n" << text;
    }
}
