// tracer_texture_mapping_test.cpp — pbrt-v4's texture mappings (spherical,
// cylindrical, planar, 3D) and procedural textures (fbm, wrinkled, windy, dots,
// directionmix): shaders/tracer/texture.h and noise.h, parsed by
// host/scene/pbrt_textures.cpp. Expectations are independent of kdar's code:
// pbrt's formulas written out again here in double (Perlin noise from its
// definition and Perlin's permutation, the mappings from the C library's atan2
// and acos), and rendered closed forms (a planar checkerboard's squares, a
// texture transform that moves them by one square, |n · dir| of directionmix).
#include "tracer/shader_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "render_scene_text.h"
#include "scene_error_text.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"
#include "tracer/perlin.h"

namespace kdar {
namespace {

// pbrt-v4's Noise (util/noise.cpp), in double.
double refGrad(int x, int y, int z, double dx, double dy, double dz) {
    const auto& P = perlinPermutation();
    const int h = P[size_t((P[size_t((P[size_t(x & 255)] + y) & 255)] + z) & 255)] & 15;
    const double u = h < 8 || h == 12 || h == 13 ? dx : dy;
    const double v = h < 4 || h == 12 || h == 13 ? dy : dz;
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

double refWeight(double t) { return 6 * std::pow(t, 5) - 15 * std::pow(t, 4) + 10 * std::pow(t, 3); }
double lerp(double t, double a, double b) { return (1 - t) * a + t * b; }

double refNoise(double x, double y, double z) {
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const int ix = int(static_cast<long long>(fx) & 255), iy = int(static_cast<long long>(fy) & 255),
              iz = int(static_cast<long long>(fz) & 255);
    const double dx = x - fx, dy = y - fy, dz = z - fz;
    double w[2][2][2];
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            for (int c = 0; c < 2; ++c) w[a][b][c] = refGrad(ix + a, iy + b, iz + c, dx - a, dy - b, dz - c);
    const double wx = refWeight(dx), wy = refWeight(dy), wz = refWeight(dz);
    const double y0 = lerp(wy, lerp(wx, w[0][0][0], w[1][0][0]), lerp(wx, w[0][1][0], w[1][1][0]));
    const double y1 = lerp(wy, lerp(wx, w[0][0][1], w[1][0][1]), lerp(wx, w[0][1][1], w[1][1][1]));
    return lerp(wz, y0, y1);
}

double refFractal(glm::dvec3 p, double omega, int octaves, bool turbulence) {
    double sum = 0.0, lambda = 1.0, o = 1.0;
    for (int i = 0; i < octaves; ++i) {
        const double n = refNoise(lambda * p.x, lambda * p.y, lambda * p.z);
        sum += o * (turbulence ? std::abs(n) : n);
        lambda *= 1.99;
        o *= omega;
    }
    return turbulence ? sum + 0.2 * o : sum;  // pbrt's Turbulence at a zero footprint
}

bool refInsideDot(double s, double t) {
    const double sc = std::floor(s + 0.5), tc = std::floor(t + 0.5);
    if (!(refNoise(sc + 0.5, tc + 0.5, 0.5) > 0)) return false;
    const double sh = 0.5 - 0.35;
    const double s0 = sc + sh * refNoise(sc + 1.5, tc + 2.8, 0.5), t0 = tc + sh * refNoise(sc + 4.5, tc + 9.8, 0.5);
    return (s - s0) * (s - s0) + (t - t0) * (t - t0) < 0.35 * 0.35;
}

// The shared texture code with Perlin's permutation at kdarImages[0] and the
// test's ops in kdarTexOps.
struct TextureKernel {
    std::vector<float> images;
    std::vector<shader::GpuTexOp> ops;
    shader::BvhKernel k;
    TextureKernel() {
        for (std::uint8_t v : perlinPermutation()) images.push_back(float(v));
        k.kdarImages = images.data();
    }
    glm::vec3 eval(const shader::GpuTexOp& op, glm::vec2 uv, glm::vec3 p, glm::vec3 n) {
        ops = {op};
        k.kdarTexOps = ops.data();
        return k.trEvalTexture(0u, 1u, k.trTexCtx(uv, p, n), true);
    }
};

shader::GpuTexOp identityOp(std::uint32_t kind) {
    shader::GpuTexOp op{};
    op.op = glm::uvec4(kind, 0u, 0u, 0u);
    op.toTexX = glm::vec4(1, 0, 0, 0);
    op.toTexY = glm::vec4(0, 1, 0, 0);
    op.toTexZ = glm::vec4(0, 0, 1, 0);
    return op;
}

TEST(TextureNoise, NoiseIsPbrtsPerlinNoise) {
    TextureKernel t;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(-600.0f, 600.0f);
    double worst = 0.0, largest = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 p(U(rng), U(rng), i % 3 == 0 ? 0.5f : U(rng));
        const double want = refNoise(p.x, p.y, p.z);
        worst = std::max(worst, std::abs(double(t.k.trNoise(0u, p)) - want));
        largest = std::max(largest, std::abs(want));
    }
    EXPECT_LT(worst, 1e-5) << "float against pbrt's definition in double";
    EXPECT_GT(largest, 0.5) << "the noise varies";
    // Gradient noise is 0 at every lattice point, negative ones included.
    for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(3, -7, 250), glm::vec3(-256, 17, -1), glm::vec3(1e6f, 2, 3)})
        EXPECT_EQ(t.k.trNoise(0u, p), 0.0f) << p.x << " " << p.y << " " << p.z;
    // The lattice repeats every 256 cells (pbrt's & 255), bit for bit where
    // p + 256 is exact; non-finite coordinates read as 0.
    for (int i = -20; i < 20; ++i) {
        const glm::vec3 p(float(i) + 0.5f, 0.25f * float(i) + 0.125f, 3.75f - float(i));
        EXPECT_EQ(t.k.trNoise(0u, p), t.k.trNoise(0u, p + glm::vec3(256, -512, 1024))) << i;
    }
    EXPECT_EQ(t.k.trNoise(0u, glm::vec3(std::nanf(""), INFINITY, 0.0f)), t.k.trNoise(0u, glm::vec3(0.0f)));
}

TEST(TextureNoise, FbmWrinkledAndWindyArePbrtsSumsOfOctaves) {
    TextureKernel t;
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> U(-20.0f, 20.0f);
    for (const auto& [kind, omega, octaves] :
         {std::tuple{TR_TEX_FBM, 0.5f, 8u}, std::tuple{TR_TEX_FBM, 0.8f, 3u}, std::tuple{TR_TEX_WRINKLED, 0.5f, 8u},
          std::tuple{TR_TEX_WRINKLED, 0.3f, 1u}, std::tuple{TR_TEX_WRINKLED, 0.5f, 0u}, std::tuple{TR_TEX_WINDY, 0.0f, 0u}}) {
        shader::GpuTexOp op = identityOp(kind);
        op.value.x = omega;
        op.mapping.y = octaves;
        double worst = 0.0;
        for (int i = 0; i < 2000; ++i) {
            const glm::vec3 p(U(rng), U(rng), U(rng));
            const glm::dvec3 q(p);
            const double want = kind == TR_TEX_WINDY
                                    ? std::abs(refFractal(0.1 * q, 0.5, 3, false)) * refFractal(q, 0.5, 6, false)
                                    : refFractal(q, omega, int(octaves), kind == TR_TEX_WRINKLED);
            const glm::vec3 got = t.eval(op, glm::vec2(0.3f, 0.7f), p, glm::vec3(0, 0, 1));
            ASSERT_EQ(got.x, got.y);
            ASSERT_EQ(got.x, got.z);
            worst = std::max(worst, std::abs(double(got.x) - want));
        }
        EXPECT_LT(worst, 2e-4) << "kind " << kind << " omega " << omega << " octaves " << octaves;
    }
    // The point is taken in the texture's space: a translation by 0.5 moves the
    // integer lattice (where fbm's first octave is 0).
    shader::GpuTexOp op = identityOp(TR_TEX_FBM);
    op.value.x = 0.5f;
    op.mapping.y = 1u;
    EXPECT_EQ(t.eval(op, glm::vec2(0), glm::vec3(2, 3, 4), glm::vec3(0)).x, 0.0f);
    op.toTexX.w = 0.5f;
    EXPECT_NEAR(t.eval(op, glm::vec2(0), glm::vec3(2, 3, 4), glm::vec3(0)).x, refNoise(2.5, 3, 4), 1e-6);
    EXPECT_NE(refNoise(2.5, 3, 4), 0.0);
}

// pbrt-v4's MarbleTexture, in double: sin of the fbm-perturbed height, then
// 1.5 × a cubic Bézier (de Casteljau) through four of its nine colours.
glm::dvec3 refMarble(glm::dvec3 p, double omega, int octaves, double scale, double variation) {
    const glm::dvec3 c[9] = {{.58, .58, .6}, {.58, .58, .6}, {.58, .58, .6}, {.5, .5, .5},   {.6, .59, .58},
                             {.58, .58, .6}, {.58, .58, .6}, {.2, .2, .33},  {.58, .58, .6}};
    p *= scale;
    const double m = p.y + variation * refFractal(p, omega, octaves, false);
    double t = 0.5 + 0.5 * std::sin(m);
    const int first = std::min(int(std::floor(t * 6)), 5);
    t = t * 6 - first;
    auto L = [t](glm::dvec3 a, glm::dvec3 b) { return (1 - t) * a + t * b; };
    const glm::dvec3 c01 = L(c[first], c[first + 1]), c12 = L(c[first + 1], c[first + 2]),
                     c23 = L(c[first + 2], c[first + 3]);
    return 1.5 * L(L(c01, c12), L(c12, c23));
}

TEST(TextureNoise, MarbleIsPbrtsMarble) {
    TextureKernel t;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(-30.0f, 30.0f);
    for (const auto& [omega, octaves, scale, variation] :
         {std::tuple{0.5f, 8u, 1.0f, 0.2f}, std::tuple{0.7f, 3u, 4.0f, 1.5f}, std::tuple{0.5f, 0u, 0.3f, 0.0f}}) {
        shader::GpuTexOp op = identityOp(TR_TEX_MARBLE);
        op.value = glm::vec4(omega, scale, variation, 0.0f);
        op.mapping.y = octaves;
        double worst = 0.0, lo = 1.0, hi = 0.0;
        for (int i = 0; i < 4000; ++i) {
            const glm::vec3 p(U(rng), U(rng), U(rng));
            const glm::dvec3 want = refMarble(glm::dvec3(p), omega, int(octaves), scale, variation);
            const glm::vec3 got = t.eval(op, glm::vec2(0), p, glm::vec3(0));
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(double(got[k]) - want[k]));
            lo = std::min(lo, want.x);
            hi = std::max(hi, want.x);
        }
        // sin's argument carries fbm's float error times the scale (up to ~1e-4 here).
        EXPECT_LT(worst, 5e-4) << omega << " " << octaves << " " << scale << " " << variation;
        EXPECT_GT(hi - lo, 0.2) << "the veins' colours are reached";
    }
}

TEST(TextureMapping, SphericalCylindricalAndPlanarArePbrtsFormulas) {
    TextureKernel t;
    std::mt19937 rng(6);
    std::normal_distribution<float> N(0.0f, 2.0f);
    // Texture space ← world: a rotation about z by 30°, a scale and a translation.
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    const glm::dmat3 R(c, s, 0, -s, c, 0, 0, 0, 1);  // columns
    const glm::dvec3 scale(2.0, 0.5, 1.5), shift(0.3, -0.2, 0.7);
    auto toTex = [&](glm::dvec3 p) { return (R * p) * scale + shift; };
    auto setRows = [&](shader::GpuTexOp& op) {
        for (int r = 0; r < 3; ++r) {
            const glm::vec4 row(R[0][r] * scale[r], R[1][r] * scale[r], R[2][r] * scale[r], shift[r]);
            (r == 0 ? op.toTexX : r == 1 ? op.toTexY : op.toTexZ) = row;
        }
    };
    auto circular = [](double a, double b) { return std::min(std::abs(a - b), 1.0 - std::abs(a - b)); };
    for (std::uint32_t mapping : {TR_TEX_MAP_SPHERICAL, TR_TEX_MAP_CYLINDRICAL, TR_TEX_MAP_PLANAR}) {
        shader::GpuTexOp op = identityOp(TR_TEX_CHECKERBOARD);
        setRows(op);
        op.mapping.x = mapping;
        op.planeS = glm::vec4(0.5f, -1.0f, 2.0f, 0.0f);
        op.planeT = glm::vec4(0.0f, 3.0f, 0.25f, 0.0f);
        op.map = glm::vec4(7.0f, 9.0f, 0.125f, -0.5f);  // planar: udelta, vdelta (the scales unused)
        double worst = 0.0;
        for (int i = 0; i < 20000; ++i) {
            const glm::vec3 p(N(rng), N(rng), N(rng));
            const glm::dvec3 q = toTex(glm::dvec3(p));
            const glm::vec2 st = t.k.trTexMap2D(op, t.k.trTexCtx(glm::vec2(0.9f, 0.1f), p, glm::vec3(0, 0, 1)));
            double es, et;
            if (mapping == TR_TEX_MAP_SPHERICAL) {
                const double r = glm::length(q);
                double phi = std::atan2(q.y, q.x);
                if (phi < 0) phi += 2 * M_PI;
                es = std::abs(st.x - std::acos(std::clamp(q.z / r, -1.0, 1.0)) / M_PI);
                et = circular(st.y, phi / (2 * M_PI));
                ASSERT_GE(st.y, 0.0f);
                ASSERT_LT(st.y, 1.0f);
            } else if (mapping == TR_TEX_MAP_CYLINDRICAL) {
                es = circular(st.x, (M_PI + std::atan2(q.y, q.x)) / (2 * M_PI));
                et = std::abs(st.y - q.z) / std::max(1.0, std::abs(q.z));
                ASSERT_GT(st.x, -1e-6f);
                ASSERT_LE(st.x, 1.0f);
            } else {
                es = std::abs(st.x - (0.125 + glm::dot(q, glm::dvec3(0.5, -1.0, 2.0)))) / (1.0 + glm::length(q));
                et = std::abs(st.y - (-0.5 + glm::dot(q, glm::dvec3(0.0, 3.0, 0.25)))) / (1.0 + glm::length(q));
            }
            worst = std::max({worst, es, et});
        }
        // The arithmetic arctangent is within 1e-6 of a turn (tmath.h); the rest is rounding.
        EXPECT_LT(worst, 4e-6) << "mapping " << mapping;
    }
    // pbrt's values at the axes: cylindrical s = ½ along +x, 1 along −x (atan2 = π), ¾ along +y.
    shader::GpuTexOp op = identityOp(TR_TEX_CHECKERBOARD);
    op.mapping.x = TR_TEX_MAP_CYLINDRICAL;
    EXPECT_NEAR(t.k.trTexMap2D(op, t.k.trTexCtx(glm::vec2(0), glm::vec3(1, 0, 5), glm::vec3(0))).x, 0.5f, 2e-6);
    EXPECT_NEAR(t.k.trTexMap2D(op, t.k.trTexCtx(glm::vec2(0), glm::vec3(-1, 0, 5), glm::vec3(0))).x, 1.0f, 2e-6);
    EXPECT_NEAR(t.k.trTexMap2D(op, t.k.trTexCtx(glm::vec2(0), glm::vec3(0, 1, 5), glm::vec3(0))).x, 0.75f, 2e-6);
    EXPECT_EQ(t.k.trTexMap2D(op, t.k.trTexCtx(glm::vec2(0), glm::vec3(0, 1, 5), glm::vec3(0))).y, 5.0f);
}

TEST(TextureNoise, DotsArePbrtsPolkaDots) {
    TextureKernel t;
    shader::GpuTexOp op = identityOp(TR_TEX_DOTS);
    op.map = glm::vec4(1, 1, 0, 0);
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> U(-60.0f, 60.0f);
    int inside = 0, wrong = 0;
    for (int i = 0; i < 40000; ++i) {
        const float s = U(rng), tt = U(rng);
        const bool want = refInsideDot(s, tt);
        const bool got = t.k.trInsidePolkaDot(0u, s, tt);
        inside += want ? 1 : 0;
        if (got != want) {  // only where float and double round the circle's edge differently
            const double sc = std::floor(s + 0.5), tc = std::floor(tt + 0.5);
            const double s0 = sc + 0.15 * refNoise(sc + 1.5, tc + 2.8, 0.5);
            const double t0 = tc + 0.15 * refNoise(sc + 4.5, tc + 9.8, 0.5);
            const double d2 = (s - s0) * (s - s0) + (tt - t0) * (tt - t0);
            if (std::abs(d2 - 0.35 * 0.35) > 1e-4) ++wrong;
        }
    }
    EXPECT_EQ(wrong, 0);
    // A dot covers π·0.35² ≈ 0.385 of a cell; about half the cells have one.
    EXPECT_GT(inside, 40000 * 0.12);
    EXPECT_LT(inside, 40000 * 0.30);
}

// The camera at z = −1 looking +z with a 90° field of view sees exactly the
// quad [−1, 1]² at z = 0 under a sky of radiance 1: a diffuse pixel shows its
// reflectance exactly (tracer_texture_test.cpp). Image right = +x, top = +y.
std::string quadScene(const std::string& material) {
    return "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
           "Film \"rgb\" \"integer xresolution\" 32 \"integer yresolution\" 32 \"string filename\" \"x.exr\"\n"
           "WorldBegin\nLightSource \"infinite\" \"rgb L\" [1 1 1]\n" +
           material +
           "\nShape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
           "\"integer indices\" [0 2 1 0 3 2]\n";
}

const TracerKind kTracers[] = {TracerKind::Shared, TracerKind::Embree};

RenderResult render(const std::string& text, const test::TempDir& dir, int spp, TracerKind tracer) {
    return test::renderSceneText(text, dir.file("scene.pbrt"), 32, 32, spp, tracer, 7);
}

float green(const RenderResult& r, int x, int y) { return r.image.rgb[(size_t(y) * r.image.width + x) * 3 + 1]; }

TEST(TextureMapping, APlanarCheckerboardTilesTheQuadAndMovesWithItsTransform) {
    test::TempDir dir("kdar-texmap");
    // Squares of ½ (8 pixels): pixel (i, j) lies wholly in the square of its centre.
    const std::string tex = "Texture \"c\" \"spectrum\" \"checkerboard\" \"string mapping\" \"planar\" "
                            "\"vector3 v1\" [2 0 0] \"vector3 v2\" [0 2 0] \"rgb tex1\" [0.2 0.2 0.2] "
                            "\"rgb tex2\" [0.8 0.8 0.8]\n";
    const std::string mat = "Material \"diffuse\" \"texture reflectance\" \"c\"";
    // The same squares from a 3D checkerboard (z = 0 moved to the middle of a cell).
    const std::string tex3 = "AttributeBegin\nTranslate 0 0 -0.25\nScale 0.5 0.5 0.5\nTexture \"c\" \"spectrum\" "
                             "\"checkerboard\" \"integer dimension\" 3 \"rgb tex1\" [0.2 0.2 0.2] \"rgb tex2\" "
                             "[0.8 0.8 0.8]\nAttributeEnd\n";
    for (TracerKind tracer : kTracers)
        for (int variant = 0; variant < 3; ++variant) {
            // variant 1: the texture's space moved by one square along x.
            const std::string text = variant == 0   ? tex + mat
                                     : variant == 1 ? "AttributeBegin\nTranslate 0.5 0 0\n" + tex + "AttributeEnd\n" + mat
                                                    : tex3 + mat;
            const RenderResult r = render(quadScene(text), dir, 4, tracer);
            int wrong = 0;
            for (int j = 0; j < 32; ++j)
                for (int i = 0; i < 32; ++i) {
                    const double x = -1.0 + (i + 0.5) / 16.0, y = 1.0 - (j + 0.5) / 16.0;
                    const int parity = int(std::floor(2.0 * x) + std::floor(2.0 * y) + (variant == 1 ? 1 : 0)) & 1;
                    const float want = parity == 0 ? 0.2f : 0.8f;
                    if (std::abs(green(r, i, j) - want) > 1e-5f) ++wrong;
                }
            EXPECT_EQ(wrong, 0) << "variant " << variant << " tracer " << int(tracer);
        }
}

TEST(TextureMapping, DirectionMixWeighsTex1ByTheNormalAlongItsDirection) {
    test::TempDir dir("kdar-texmap");
    auto value = [&](const std::string& prefix, const std::string& dir3, TracerKind tracer) {
        const std::string text = prefix + "Texture \"d\" \"spectrum\" \"directionmix\" \"rgb tex1\" [0.2 0.2 0.2] "
                                          "\"rgb tex2\" [0.8 0.8 0.8] \"vector3 dir\" [" +
                                 dir3 + "]\n" + (prefix.empty() ? "" : "AttributeEnd\n") + "Material \"diffuse\" \"texture reflectance\" \"d\"";
        const RenderResult r = render(quadScene(text), dir, 4, tracer);
        return green(r, 5, 20);
    };
    for (TracerKind tracer : kTracers) {
        EXPECT_NEAR(value("", "0 0 1", tracer), 0.2f, 1e-5f) << "n along dir: tex1";
        EXPECT_NEAR(value("", "0 0 -3", tracer), 0.2f, 1e-5f) << "either side, any length";
        EXPECT_NEAR(value("", "1 0 0", tracer), 0.8f, 1e-5f) << "n across dir: tex2";
        const double a = 1.0 / std::sqrt(2.0);
        EXPECT_NEAR(value("", "1 0 1", tracer), 0.2 * a + 0.8 * (1 - a), 1e-5) << "|n·dir| = 1/√2";
        // dir is in the CTM's space: rotated about y by 90°, +x becomes −z (along n).
        EXPECT_NEAR(value("AttributeBegin\nRotate 90 0 1 0\n", "1 0 0", tracer), 0.2f, 1e-5f);
    }
}

// Bump mapping evaluates the displacement at the hit moved by du·dpdu (and
// dv·dpdv), as pbrt's shifted contexts: a planar mapping equal to the uv one
// (s = ½ + x/2 = u) tilts the normal as tracer_texture_test.cpp's uv-mapped
// ramp does, to normalize(−h, 0, −1), lit by a distant light l: dot(n, l)/π.
TEST(TextureMapping, BumpOfAPointMappedDisplacementFollowsTheShiftedPoint) {
    test::TempDir dir("kdar-texmap");
    const float h = 0.5f;
    Image ramp(2, 1);  // clamp, bilinear: d = h·(2s − ½) for s in [¼, ¾]
    ramp.rgb = {0, 0, 0, h, h, h};
    writeExr(dir.file("ramp.exr"), ramp);
    const glm::dvec3 l = glm::normalize(glm::dvec3(1.0, 0.5, -2.0));
    const std::string text =
        "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
        "Film \"rgb\" \"integer xresolution\" 32 \"integer yresolution\" 32\nWorldBegin\n"
        "LightSource \"distant\" \"point3 from\" [1 0.5 -2] \"point3 to\" [0 0 0] \"rgb L\" [1 1 1]\n"
        "Texture \"ramp\" \"float\" \"imagemap\" \"string filename\" \"ramp.exr\" \"string wrap\" \"clamp\"\n"
        "  \"string mapping\" \"planar\" \"vector3 v1\" [0.5 0 0] \"float udelta\" 0.5 \"vector3 v2\" [0 0.5 0] "
        "\"float vdelta\" 0.5\n"
        "Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"texture displacement\" \"ramp\"\n"
        "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
        "\"integer indices\" [0 2 1 0 3 2]\n";
    const double bumped = glm::dot(glm::normalize(glm::dvec3(-h, 0.0, -1.0)), l) / M_PI, flat = -l.z / M_PI;
    ASSERT_GT(std::abs(bumped - flat), 0.05) << "the two are told apart";
    for (TracerKind tracer : kTracers) {
        const RenderResult b = render(text, dir, 4, tracer);
        for (int x = 11; x <= 20; ++x)  // s in (0.34, 0.66): the ramp's linear part
            for (int y : {4, 16, 27}) EXPECT_NEAR(green(b, x, y), bumped, 2e-4 * bumped) << x << " " << y;
    }
}

// Every error below is the parser's.
std::string errorOf(const std::string& text, const test::TempDir& dir) {
    return test::sceneErrorOf(text, dir.file("scene.pbrt"));
}

TEST(TextureMapping, BadMappingsAndNoiseParametersAreErrorsNamingWhatAndWhere) {
    test::TempDir dir("kdar-texmap");
    const std::string head = "WorldBegin\nLightSource \"point\"\n";
    auto expectIn = [](const std::string& msg, std::initializer_list<const char*> parts) {
        for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    };
    expectIn(errorOf(head + "Texture \"f\" \"float\" \"fbm\" \"integer octaves\" 40\n", dir),
             {"scene.pbrt:3:", "'octaves' must lie in 0 ... 32 (given 40)"});
    expectIn(errorOf(head + "Texture \"f\" \"spectrum\" \"wrinkled\"\n", dir),
             {"scene.pbrt:3:", "\"wrinkled\" is a float texture in pbrt-v4"});
    expectIn(errorOf(head + "Texture \"d\" \"spectrum\" \"directionmix\" \"vector3 dir\" [0 0 0]\n", dir),
             {"scene.pbrt:3:", "'dir' (in world space) must be a nonzero finite direction"});
    expectIn(errorOf(head + "Texture \"c\" \"float\" \"checkerboard\" \"integer dimension\" 4\n", dir),
             {"scene.pbrt:3:", "'dimension' must be 2 or 3 (given 4)"});
    expectIn(errorOf(head + "Scale 0 1 1\nTexture \"f\" \"float\" \"fbm\"\n", dir),
             {"scene.pbrt:4:", "the current transformation is singular"});
    expectIn(errorOf(head + "Texture \"c\" \"float\" \"checkerboard\" \"string mapping\" \"planar\"\n"
                            "Shape \"sphere\" \"texture alpha\" \"c\"\n",
                     dir),
             {"scene.pbrt:4:", "alpha texture \"c\" (", "scene.pbrt:3:", "uv-mapped textures"});
    expectIn(errorOf(head + "Texture \"f\" \"float\" \"fbm\"\nTexture \"m\" \"float\" \"mix\" \"texture amount\" \"f\"\n"
                            "Shape \"sphere\" \"texture alpha\" \"m\"\n",
                     dir),
             {"scene.pbrt:5:", "alpha texture \"f\""});
    // pbrt reads no scale for a planar mapping: accepted and recorded, not an error.
    expectIn(errorOf(head + "Texture \"c\" \"float\" \"checkerboard\" \"string mapping\" \"planar\" \"float uscale\" 2\n",
                     dir),
             {"(no error)"});
}

}  // namespace
}  // namespace kdar
