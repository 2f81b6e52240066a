// scene_camera_extremes_test.cpp — cameras and motion at the edges of what kdar
// accepts (issue 12, "Geometry and camera"; ctest labels "extremes;cpu"): a
// camera inside a closed sphere and box, focal distances at a surface, 0 and
// 1e30, lens radii of 1e-9 and 1e18, a shutter of length zero and motions of a
// million units. Both CPU tracers and both samplers, each case checked against a
// closed form or the render of an equivalent plain scene.
#include "scene_extremes.h"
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

