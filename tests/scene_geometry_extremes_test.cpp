// scene_geometry_extremes_test.cpp — geometry at the edges of what kdar accepts
// (issue 12, "Geometry and camera"; docs/limits.md, "Scene numbers and
// geometry"; ctest labels "extremes;cpu"): degenerate and needle triangles,
// whole scenes scaled from 1e-12 to 1e12, coordinates beyond the range (an
// error naming file:line), and the lavapipe crosscheck of these scenes. Every
// case renders small through both CPU tracers (Embree, shared) and both the
// kd-tree and the random sampler, and is checked against an expectation of its
// own: a closed form, the render of an equivalent plain scene, or the error.
#include "scene_extremes.h"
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
        {head + "Shape \"sphere\" \"float radius\" 1e-20\n", ":4:1:", "the radius 1e-20 is below"},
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
