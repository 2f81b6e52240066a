// tracer_texture_test.cpp — textures (shaders/tracer/texture.h, parsed by
// host/scene/pbrt_textures.cpp, images read by host/tracer/texture_images.cpp)
// against closed forms. A diffuse quad filling the view under a sky of
// radiance 1 reflects exactly its reflectance (direct lighting of a plane by a
// constant sky has no noise), so the image shows the texture: its mean is the
// texels' mean (bilinear lookups with repeat wrapping integrate to it), its
// corners the image's corner texels in pbrt's orientation (t flipped: the
// file's first row at v = 1), a checkerboard its two values, scale and mix
// their products and blends, an 8-bit PNG its sRGB-decoded value. The sphere's
// (u, v) follows pbrt's φ/2π and 1 − θ/π. Both tracers render every case.
#include "tracer/shader_kernels.h"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <random>
#include <string>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "kdar/sampler.h"
#include "render_scene_text.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "temp_dir.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

const TracerKind kTracers[] = {TracerKind::Shared, TracerKind::Embree};

// The camera at z = −1 looking +z with a 90° field of view sees exactly the
// quad [−1, 1]² at z = 0 (image left = −x, top = +y), whose (u, v) runs from
// (0, 0) at (−1, −1) to (1, 1) at (1, 1).
std::string quadScene(const std::string& material, int res) {
    return "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
           "Film \"rgb\" \"integer xresolution\" " +
           std::to_string(res) + " \"integer yresolution\" " + std::to_string(res) +
           " \"string filename\" \"x.exr\"\nWorldBegin\nLightSource \"infinite\" \"rgb L\" [1 1 1]\n" + material +
           "\nShape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
           "\"integer indices\" [0 2 1 0 3 2]\n";
}

RenderResult render(const std::string& text, const std::string& dir, int res, int spp, TracerKind tracer) {
    return test::renderSceneText(text, dir + "/scene.pbrt", res, res, spp, tracer, 11);
}

glm::vec3 pixel(const RenderResult& r, int x, int y) {
    const size_t p = (size_t(y) * r.image.width + x) * 3;
    return {r.image.rgb[p], r.image.rgb[p + 1], r.image.rgb[p + 2]};
}

double meanGreen(const RenderResult& r) {
    double m = 0.0;
    for (size_t p = 0; p < r.image.pixelCount(); ++p) m += r.image.rgb[p * 3 + 1];
    return m / double(r.image.pixelCount());
}

void writeTexture(const std::string& path, int w, int h, const std::vector<float>& rgb) {
    Image img(w, h);
    img.rgb = rgb;
    writeExr(path, img);
}

void writePng8(const std::string& path, int w, int h, std::uint8_t value) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(w);
    image.height = png_uint_32(h);
    image.format = PNG_FORMAT_RGB;
    std::vector<std::uint8_t> px(size_t(w) * h * 3, value);
    ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, px.data(), 0, nullptr)) << image.message;
}

// An RGBA PNG (8-bit) or a 16-bit RGB one, every sample `value`.
void writePng(const std::string& path, int w, int h, std::uint32_t format, std::uint16_t value, std::uint8_t alpha) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(w);
    image.height = png_uint_32(h);
    image.format = format;
    const int channels = PNG_IMAGE_PIXEL_CHANNELS(format);
    if (format & PNG_FORMAT_FLAG_LINEAR) {
        std::vector<std::uint16_t> px(size_t(w) * h * channels, value);
        ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, px.data(), 0, nullptr)) << image.message;
    } else {
        std::vector<std::uint8_t> px(size_t(w) * h * channels, std::uint8_t(value));
        for (size_t p = 0; channels == 4 && p < px.size(); p += 4) px[p + 3] = alpha;
        ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, px.data(), 0, nullptr)) << image.message;
    }
}

TEST(TracerTexture, AnImageMapShowsItsTexelsMeanAndCornersInPbrtsOrientation) {
    test::TempDir dir("kdar-tex");
    // 4 × 2 texels, distinct, in [0, 1] (a reflectance is clamped to it).
    std::vector<float> rgb;
    double mean = 0.0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 4; ++i) {
            const float v = 0.1f + 0.1f * float(i + 4 * j);
            rgb.insert(rgb.end(), {v, v, v});
            mean += v / 8.0;
        }
    writeTexture(dir.file("t.exr"), 4, 2, rgb);
    for (TracerKind tracer : kTracers) {
        const std::string tex = "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"t.exr\"\n"
                                "Material \"diffuse\" \"texture reflectance\" \"t\"";
        const RenderResult r = render(quadScene(tex, 32), dir.path.string(), 32, 16, tracer);
        EXPECT_NEAR(meanGreen(r), mean, 0.004) << "bilinear with repeat wrapping integrates to the texels' mean";
        // Clamp wrapping: the corners of the view are the corner texels exactly.
        const std::string clamp = "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"t.exr\" \"string "
                                  "wrap\" \"clamp\"\nMaterial \"diffuse\" \"texture reflectance\" \"t\"";
        const RenderResult c = render(quadScene(clamp, 32), dir.path.string(), 32, 4, tracer);
        EXPECT_NEAR(pixel(c, 0, 0).y, rgb[0], 1e-5) << "top left: the file's first texel";
        EXPECT_NEAR(pixel(c, 31, 0).y, rgb[3 * 3], 1e-5) << "top right: the end of its first row";
        EXPECT_NEAR(pixel(c, 0, 31).y, rgb[4 * 3], 1e-5) << "bottom left: its last row";
        EXPECT_NEAR(pixel(c, 31, 31).y, rgb[7 * 3], 1e-5);
        // "black" beyond the edges: uscale 2 shows the image in the bottom-left
        // quarter of the view and black elsewhere.
        const std::string black = "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"t.exr\" \"string "
                                  "wrap\" \"black\" \"float uscale\" 2 \"float vscale\" 2\n"
                                  "Material \"diffuse\" \"texture reflectance\" \"t\"";
        const RenderResult b = render(quadScene(black, 32), dir.path.string(), 32, 4, tracer);
        EXPECT_EQ(pixel(b, 31, 0).y, 0.0f);
        EXPECT_GT(pixel(b, 4, 28).y, 0.05f);
        // scale and invert: 1 − 2·v, clamped at 0.
        const std::string inv = "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"t.exr\" \"string "
                                "wrap\" \"clamp\" \"float scale\" 2 \"bool invert\" true\n"
                                "Material \"diffuse\" \"texture reflectance\" \"t\"";
        const RenderResult iv = render(quadScene(inv, 32), dir.path.string(), 32, 4, tracer);
        EXPECT_NEAR(pixel(iv, 0, 0).y, 1.0f - 2.0f * rgb[0], 1e-5);
        EXPECT_EQ(pixel(iv, 31, 31).y, 0.0f) << "1 − 2·0.8 clamped to 0";
    }
}

TEST(TracerTexture, PngTexelsAreDecodedFromSrgbUnlessLinear) {
    test::TempDir dir("kdar-tex");
    writePng8(dir.file("grey.png"), 4, 4, 128);
    const double srgb = std::pow((128.0 / 255.0 + 0.055) / 1.055, 2.4);
    for (TracerKind tracer : kTracers) {
        const RenderResult s = render(quadScene("Texture \"g\" \"spectrum\" \"imagemap\" \"string filename\" \"grey.png\"\n"
                                                "Material \"diffuse\" \"texture reflectance\" \"g\"",
                                                8),
                                      dir.path.string(), 8, 2, tracer);
        EXPECT_NEAR(pixel(s, 3, 3).y, srgb, 1e-5);
        const RenderResult l = render(quadScene("Texture \"g\" \"spectrum\" \"imagemap\" \"string filename\" \"grey.png\" "
                                                "\"string encoding\" \"linear\"\n"
                                                "Material \"diffuse\" \"texture reflectance\" \"g\"",
                                                8),
                                      dir.path.string(), 8, 2, tracer);
        EXPECT_NEAR(pixel(l, 3, 3).y, 128.0 / 255.0, 1e-5);
    }
    // Alpha is dropped, not composited (a transparent texel keeps its colour);
    // 16-bit samples keep their 16 bits.
    writePng(dir.file("clear.png"), 4, 4, PNG_FORMAT_RGBA, 200, 0);
    writePng(dir.file("deep.png"), 4, 4, PNG_FORMAT_LINEAR_RGB, 40000, 0);
    for (const auto& [file, want] : {std::pair{"clear.png", 200.0 / 255.0}, std::pair{"deep.png", 40000.0 / 65535.0}}) {
        const RenderResult r = render(quadScene(std::string("Texture \"g\" \"spectrum\" \"imagemap\" \"string filename\" \"") +
                                                    file + "\" \"string encoding\" \"linear\"\n"
                                                           "Material \"diffuse\" \"texture reflectance\" \"g\"",
                                                8),
                                      dir.path.string(), 8, 2, TracerKind::Shared);
        EXPECT_NEAR(pixel(r, 3, 3).y, want, 1e-6) << file;
    }
}

TEST(TracerTexture, CheckerboardScaleAndMixGiveTheirClosedForms) {
    test::TempDir dir("kdar-tex");
    for (TracerKind tracer : kTracers) {
        // 4 × 4 squares of 0.2 (even: the bottom-left one) and 0.9.
        const RenderResult c = render(quadScene("Texture \"c\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [0.2 0.2 0.2] "
                                                "\"rgb tex2\" [0.9 0.9 0.9] \"float uscale\" 4 \"float vscale\" 4\n"
                                                "Material \"diffuse\" \"texture reflectance\" \"c\"",
                                                32),
                                      dir.path.string(), 32, 16, tracer);
        EXPECT_NEAR(pixel(c, 3, 28).y, 0.2, 1e-5) << "bottom left: floor(s) + floor(t) = 0, tex1";
        EXPECT_NEAR(pixel(c, 12, 28).y, 0.9, 1e-5) << "its right neighbour, tex2";
        EXPECT_NEAR(pixel(c, 12, 20).y, 0.2, 1e-5);
        EXPECT_NEAR(meanGreen(c), 0.55, 1e-3) << "equal areas";
        // scale: 0.6 × 0.5; mix of that and a constant 0.9 by a float amount 0.25.
        const std::string textures =
            "Texture \"half\" \"float\" \"constant\" \"float value\" 0.5\n"
            "Texture \"s\" \"spectrum\" \"scale\" \"rgb tex\" [0.6 0.6 0.6] \"texture scale\" \"half\"\n"
            "Texture \"m\" \"spectrum\" \"mix\" \"texture tex1\" \"s\" \"rgb tex2\" [0.9 0.9 0.9] \"float amount\" 0.25\n";
        const RenderResult s =
            render(quadScene(textures + "Material \"diffuse\" \"texture reflectance\" \"s\"", 8), dir.path.string(), 8,
                   2, tracer);
        EXPECT_NEAR(pixel(s, 4, 4).y, 0.3, 1e-6);
        const RenderResult m =
            render(quadScene(textures + "Material \"diffuse\" \"texture reflectance\" \"m\"", 8), dir.path.string(), 8,
                   2, tracer);
        EXPECT_NEAR(pixel(m, 4, 4).y, 0.75 * 0.3 + 0.25 * 0.9, 1e-6);
        // A diffuse transmitter's transmittance texture: seen from behind, the
        // quad lets through T of the sky (plus R reflected on the camera's side).
        const RenderResult t = render(
            quadScene("Texture \"tt\" \"spectrum\" \"constant\" \"rgb value\" [0.4 0.4 0.4]\n"
                      "Material \"diffusetransmission\" \"rgb reflectance\" [0.1 0.1 0.1] \"texture transmittance\" \"tt\"",
                      8),
            dir.path.string(), 8, 64, tracer);
        EXPECT_NEAR(meanGreen(t), 0.5, 0.02);
    }
}

// Renders `textured` (whose textures are checkerboards of 4 × 4 squares, 8 × 8
// pixels each, tex1 in the even ones) beside `even` and `odd`, the uniform
// materials of each square's value, all lit by the quad scene's sky and a
// distant light. A point's texture value is all that differs, so every pixel
// 3 or more pixels inside a square must be the bits of its square's uniform
// image; `distinct` counts those pixels where the two uniform images differ.
struct SquareCheck {
    int wrong = 0, distinct = 0, checked = 0;
};
SquareCheck checkSquares(const std::string& defs, const std::string& textured, const std::string& even,
                         const std::string& odd, const std::string& dir, TracerKind tracer) {
    const std::string light = "LightSource \"distant\" \"point3 from\" [0.4 0.3 -1] \"point3 to\" [0 0 0] \"rgb L\" [3 3 3]\n";
    auto image = [&](const std::string& material) {
        return render(quadScene(light + defs + material, 32), dir, 32, 4, tracer);
    };
    const RenderResult t = image(textured), e = image(even), o = image(odd);
    SquareCheck c;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            if (x % 8 < 3 || x % 8 > 4 || y % 8 < 3 || y % 8 > 4) continue;
            // Image row 0 is the quad's top (v = 1): the bottom-left square is even.
            const bool isEven = (x / 8 + (31 - y) / 8) % 2 == 0;
            const glm::vec3 want = pixel(isEven ? e : o, x, y);
            ++c.checked;
            if (pixel(t, x, y) != want) ++c.wrong;
            if (pixel(e, x, y) != pixel(o, x, y)) ++c.distinct;
        }
    return c;
}

// A textured roughness, a conductor's textured reflectance and a mix's
// textured amount are, at each point, the material of that point's value.
TEST(TracerTexture, TexturedRoughnessReflectanceAndMixAmountAreThePointsMaterial) {
    test::TempDir dir("kdar-tex-params");
    auto checker = [](const std::string& name, const std::string& type, const std::string& v1, const std::string& v2) {
        const std::string kind = type == "float" ? "float" : "rgb";
        return "Texture \"" + name + "\" \"" + type + "\" \"checkerboard\" \"" + kind + " tex1\" " + v1 + " \"" + kind +
               " tex2\" " + v2 + " \"float uscale\" 4 \"float vscale\" 4\n";
    };
    struct Case {
        const char* what;
        std::string defs, textured, even, odd;
    };
    const std::string mixDefs = checker("amt", "float", "0", "1") +
                                "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"rgb reflectance\" [0.8 0.1 0.1]\n"
                                "MakeNamedMaterial \"metal\" \"string type\" \"conductor\" \"float roughness\" 0.2\n";
    const Case cases[] = {
        {"a conductor's roughness: smooth (0) and alpha 0.5 (pbrt's remap)", checker("r", "float", "0", "0.25"),
         "Material \"conductor\" \"texture roughness\" \"r\"", "Material \"conductor\"",
         "Material \"conductor\" \"float roughness\" 0.25"},
        {"rough glass's u and v roughness, not remapped (0.04: clamped as a given one is)",
         checker("r", "float", "0.5", "0.04"),
         "Material \"dielectric\" \"texture uroughness\" \"r\" \"texture vroughness\" \"r\" \"bool remaproughness\" false",
         "Material \"dielectric\" \"float roughness\" 0.5 \"bool remaproughness\" false",
         "Material \"dielectric\" \"float roughness\" 0.04 \"bool remaproughness\" false"},
        {"a coated conductor's base under a smooth coat: a delta material where both are smooth",
         checker("r", "float", "0", "0.09"), "Material \"coatedconductor\" \"texture conductor.roughness\" \"r\"",
         "Material \"coatedconductor\"", "Material \"coatedconductor\" \"float conductor.roughness\" 0.09"},
        {"a diffuse base's coat", checker("r", "float", "0", "0.16"),
         "Material \"coateddiffuse\" \"texture roughness\" \"r\"", "Material \"coateddiffuse\"",
         "Material \"coateddiffuse\" \"float roughness\" 0.16"},
        {"a conductor's reflectance", checker("c", "spectrum", "[0.9 0.5 0.2]", "[0.3 0.3 0.8]"),
         "Material \"conductor\" \"texture reflectance\" \"c\" \"float roughness\" 0.1",
         "Material \"conductor\" \"rgb reflectance\" [0.9 0.5 0.2] \"float roughness\" 0.1",
         "Material \"conductor\" \"rgb reflectance\" [0.3 0.3 0.8] \"float roughness\" 0.1"},
        {"a coated conductor's reflectance, relative to its coat", checker("c", "spectrum", "[0.9 0.5 0.2]", "[0.3 0.3 0.8]"),
         "Material \"coatedconductor\" \"texture reflectance\" \"c\" \"float interface.eta\" 1.7 \"float interface.roughness\" 0.04",
         "Material \"coatedconductor\" \"rgb reflectance\" [0.9 0.5 0.2] \"float interface.eta\" 1.7 \"float interface.roughness\" 0.04",
         "Material \"coatedconductor\" \"rgb reflectance\" [0.3 0.3 0.8] \"float interface.eta\" 1.7 \"float interface.roughness\" 0.04"},
        {"a coat's thickness over a diffuse base, a medium between", checker("t", "float", "0.02", "0.6"),
         "Material \"coateddiffuse\" \"texture thickness\" \"t\" \"rgb albedo\" [0.8 0.5 0.3] \"float roughness\" 0.1",
         "Material \"coateddiffuse\" \"float thickness\" 0.02 \"rgb albedo\" [0.8 0.5 0.3] \"float roughness\" 0.1",
         "Material \"coateddiffuse\" \"float thickness\" 0.6 \"rgb albedo\" [0.8 0.5 0.3] \"float roughness\" 0.1"},
        {"a coated conductor's thickness (0: no layer between, as a negative value is)", checker("t", "float", "-1", "0.3"),
         "Material \"coatedconductor\" \"texture thickness\" \"t\" \"rgb albedo\" [0.5 0.5 0.5] \"float g\" 0.3",
         "Material \"coatedconductor\" \"float thickness\" 0 \"rgb albedo\" [0.5 0.5 0.5] \"float g\" 0.3",
         "Material \"coatedconductor\" \"float thickness\" 0.3 \"rgb albedo\" [0.5 0.5 0.5] \"float g\" 0.3"},
        {"a mix's amount: 0 the first material, 1 the second", mixDefs,
         "Material \"mix\" \"string materials\" [\"red\" \"metal\"] \"texture amount\" \"amt\"", "NamedMaterial \"red\"",
         "NamedMaterial \"metal\""},
    };
    for (TracerKind tracer : kTracers)
        for (const Case& c : cases) {
            const SquareCheck r = checkSquares(c.defs, c.textured, c.even, c.odd, dir.path.string(), tracer);
            EXPECT_EQ(r.checked, 64);
            EXPECT_EQ(r.wrong, 0) << c.what;
            EXPECT_EQ(r.distinct, r.checked) << c.what << ": the two values must give different images";
        }
}

// pbrt-v4's bump mapping: a displacement d(u) = 2h(u − 1/4) (a 2 × 1 image
// of 0 and h, bilinear, clamped: linear for u in [1/4, 3/4]) on the quad
// z = 0 whose dp/du = (2, 0, 0), dp/dv = (0, 2, 0) and whose normal faces the
// camera (−z) tilts the shading normal to dpdu' × dpdv', dpdu' = dpdu +
// d'(u) · n: n' ∝ (−h, 0, −1). A white diffuse quad under a distant light
// from direction l then shows (1/π) · n'·l instead of (1/π) · n·l.
TEST(TracerTexture, BumpMappingTiltsTheShadingNormalByTheDisplacementsSlope) {
    test::TempDir dir("kdar-bump");
    const float h = 0.5f;
    writeTexture(dir.file("ramp.exr"), 2, 1, {0.0f, 0.0f, 0.0f, h, h, h});
    const glm::dvec3 l = glm::normalize(glm::dvec3(1.0, 0.5, -2.0));
    auto scene = [&](const std::string& material) {
        return "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
               "Film \"rgb\" \"integer xresolution\" 32 \"integer yresolution\" 32\nWorldBegin\n"
               "LightSource \"distant\" \"point3 from\" [1 0.5 -2] \"point3 to\" [0 0 0] \"rgb L\" [1 1 1]\n"
               "Texture \"ramp\" \"float\" \"imagemap\" \"string filename\" \"ramp.exr\" \"string wrap\" \"clamp\"\n" +
               material +
               "\nShape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
               "\"integer indices\" [0 2 1 0 3 2]\n";
    };
    const glm::dvec3 tilted = glm::normalize(glm::dvec3(-h, 0.0, -1.0));
    const double bumped = glm::dot(tilted, l) / M_PI, flat = -l.z / M_PI;
    for (TracerKind tracer : kTracers) {
        const RenderResult b = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"texture displacement\" \"ramp\""),
                                      dir.path.string(), 32, 4, tracer);
        const RenderResult f = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1]"), dir.path.string(), 32, 4, tracer);
        for (int x = 11; x <= 20; ++x)  // u in (0.34, 0.66): the ramp's linear part
            for (int y : {4, 16, 27}) {
                EXPECT_NEAR(pixel(b, x, y).y, bumped, 2e-4 * bumped) << x << " " << y;
                EXPECT_NEAR(pixel(f, x, y).y, flat, 2e-4 * flat) << x << " " << y;
            }
        EXPECT_GT(std::abs(bumped - flat), 0.05) << "the two are told apart";
        // A float image keeps its negative values (pbrt's FloatImageTexture):
        // scaled by −1 the ramp falls, and the normal tilts the other way.
        const RenderResult neg = render(
            scene("Texture \"down\" \"float\" \"imagemap\" \"string filename\" \"ramp.exr\" \"string wrap\" \"clamp\" "
                  "\"float scale\" -1\nMaterial \"diffuse\" \"rgb reflectance\" [1 1 1] \"texture displacement\" \"down\""),
            dir.path.string(), 32, 4, tracer);
        const double falling = glm::dot(glm::normalize(glm::dvec3(h, 0.0, -1.0)), l) / M_PI;
        EXPECT_NEAR(pixel(neg, 16, 16).y, falling, 2e-4 * falling);
    }
}

std::string errorOf(const std::string& text, const std::string& dir, bool render);

// pbrt-v4 makes every texture before the materials and shapes, so these may
// name a texture defined later in the file (watercolor of the public
// collection does): the image is the one of the texture defined first. A
// texture's own operands must still be defined before it, as in pbrt.
TEST(TracerTexture, MaterialsAndShapesMayNameATextureDefinedLater) {
    test::TempDir dir("kdar-tex");
    const std::string tex = "Texture \"c\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [0.2 0.3 0.4] \"rgb tex2\" "
                            "[0.9 0.8 0.7] \"float uscale\" 4 \"float vscale\" 4\n"
                            "Texture \"r\" \"float\" \"checkerboard\" \"float tex1\" 0.1 \"float tex2\" 0.4\n";
    const std::string mat = "Material \"coateddiffuse\" \"texture reflectance\" \"c\" \"texture roughness\" \"r\"";
    const std::string shape =
        "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
        "\"integer indices\" [0 2 1 0 3 2]\n";
    const std::string head = "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
                             "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n"
                             "LightSource \"infinite\" \"rgb L\" [1 1 1]\n";
    for (TracerKind tracer : kTracers) {
        const RenderResult before = render(head + tex + mat + "\n" + shape, dir.path.string(), 16, 4, tracer);
        const RenderResult after = render(head + mat + "\n" + shape + tex, dir.path.string(), 16, 4, tracer);
        EXPECT_TRUE(before.image.rgb == after.image.rgb);
        EXPECT_NE(pixel(before, 1, 1), pixel(before, 5, 1)) << "two squares of the checkerboard";
    }
    const std::string d = dir.path.string();
    const std::string w = "WorldBegin\nLightSource \"point\"\n";
    std::string e = errorOf(w + "Material \"diffuse\" \"texture reflectance\" \"wod\"\nShape \"sphere\"\n"
                                "Texture \"wood\" \"spectrum\" \"constant\"\n",
                            d, false);
    EXPECT_NE(e.find("scene.pbrt:3:20: Material \"diffuse\": no spectrum texture named \"wod\" (no Texture directive "
                     "defines it in the scene)"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("did you mean 'wood'"), std::string::npos) << e;
    e = errorOf(w + "Material \"diffuse\" \"texture reflectance\" \"f\"\nTexture \"f\" \"float\" \"constant\"\n", d,
                false);
    EXPECT_NE(e.find("there is a float texture of that name"), std::string::npos) << e;
    e = errorOf(w + "Shape \"sphere\" \"texture alpha\" \"a\"\nTexture \"a\" \"float\" \"fbm\"\n", d, false);
    EXPECT_NE(e.find("Shape: its alpha texture \"a\""), std::string::npos) << e;
    e = errorOf(w + "Texture \"m\" \"spectrum\" \"scale\" \"texture tex\" \"later\"\n"
                    "Texture \"later\" \"spectrum\" \"constant\"\n",
                d, false);
    EXPECT_NE(e.find("scene.pbrt:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("a Texture directive must define it first"), std::string::npos) << e;
}

// An RGB PNG (8-bit) of one colour.
void writePngRgb(const std::string& path, int w, int h, glm::u8vec3 rgb) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(w);
    image.height = png_uint_32(h);
    image.format = PNG_FORMAT_RGB;
    std::vector<std::uint8_t> px(size_t(w) * h * 3);
    for (size_t p = 0; p < px.size(); p += 3) px[p] = rgb.x, px[p + 1] = rgb.y, px[p + 2] = rgb.z;
    ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, px.data(), 0, nullptr)) << image.message;
}

// pbrt-v4's normal map: 2·rgb − 1 is the normal in the frame x = dpdu/|dpdu|,
// y = n × x, z = n. The quad's dpdu is +x and its normal −z (it faces the
// camera), so y = −y and a map normal (a, b, c) is (a, −b, −c) in the world: a
// white diffuse quad under a distant light from l shows (a, −b, −c)·l / π. An
// 8-bit PNG is read linearly (byte/255, not sRGB-decoded), and a normal map wins
// over a displacement given beside it, as in pbrt-v4.
TEST(TracerTexture, NormalMapTurnsTheShadingNormalInTheFrameOfDpduAndN) {
    test::TempDir dir("kdar-normalmap");
    const glm::dvec3 local = glm::normalize(glm::dvec3(-0.5, 0.3, 0.8));
    const glm::dvec3 code = local * 0.5 + 0.5;
    writeTexture(dir.file("n.exr"), 1, 1, {float(code.x), float(code.y), float(code.z)});
    const glm::u8vec3 bytes(60, 170, 220);
    writePngRgb(dir.file("n.png"), 3, 2, bytes);
    writeTexture(dir.file("ramp.exr"), 2, 1, {0.0f, 0.0f, 0.0f, 0.5f, 0.5f, 0.5f});
    const glm::dvec3 l = glm::normalize(glm::dvec3(1.0, 0.5, -2.0));
    auto scene = [&](const std::string& material) {
        return "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
               "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n"
               "LightSource \"distant\" \"point3 from\" [1 0.5 -2] \"point3 to\" [0 0 0] \"rgb L\" [1 1 1]\n"
               "Texture \"ramp\" \"float\" \"imagemap\" \"string filename\" \"ramp.exr\" \"string wrap\" \"clamp\"\n" +
               material +
               "\nShape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"point2 uv\" [0 0  1 0  1 1  0 1] "
               "\"integer indices\" [0 2 1 0 3 2]\n";
    };
    auto shown = [&](glm::dvec3 a) { return std::max(0.0, glm::dot(glm::dvec3(a.x, -a.y, -a.z), l)) / M_PI; };
    const glm::dvec3 pngLocal = glm::normalize(glm::dvec3(bytes) / 255.0 * 2.0 - 1.0);
    const double expected = shown(local), expectedPng = shown(pngLocal), flat = -l.z / M_PI;
    ASSERT_GT(std::abs(expected - flat), 0.05);
    ASSERT_GT(std::abs(expectedPng - flat), 0.05);
    // Decoded as sRGB the PNG's normal would show another value.
    auto srgb = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
    const glm::dvec3 srgbLocal = glm::normalize(
        glm::dvec3(srgb(bytes.x / 255.0), srgb(bytes.y / 255.0), srgb(bytes.z / 255.0)) * 2.0 - 1.0);
    ASSERT_GT(std::abs(shown(srgbLocal) - expectedPng), 0.02);
    for (TracerKind tracer : kTracers) {
        const std::string d = dir.path.string();
        const RenderResult n = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"string normalmap\" \"n.exr\""), d, 16, 2, tracer);
        const RenderResult png = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"string normalmap\" \"n.png\""), d, 16, 2, tracer);
        const RenderResult both = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"string normalmap\" \"n.exr\" "
                                               "\"texture displacement\" \"ramp\""), d, 16, 2, tracer);
        // The centre, where both normals face the camera (pbrt's BSDF is 0
        // where the shading normal turns from the viewer).
        for (int x = 5; x <= 11; x += 2)
            for (int y = 5; y <= 11; y += 2) {
                EXPECT_NEAR(pixel(n, x, y).y, expected, 2e-4 * expected) << x << " " << y;
                EXPECT_NEAR(pixel(png, x, y).y, expectedPng, 2e-4 * expectedPng) << x << " " << y;
            }
        EXPECT_EQ(n.image.rgb, both.image.rgb) << "the normal map wins over the displacement";
        // "" is no normal map (pbrt-v4's default).
        const RenderResult none = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"string normalmap\" \"\""), d, 16, 2, tracer);
        EXPECT_NEAR(pixel(none, 8, 8).y, flat, 2e-4 * flat);
    }
    // A map of (½, ½, ½) is no direction: the unperturbed normal (pbrt would divide 0 by 0).
    writeTexture(dir.file("half.exr"), 3, 3, std::vector<float>(27, 0.5f));
    for (TracerKind tracer : kTracers) {
        const RenderResult half = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"string normalmap\" \"half.exr\""),
                                         dir.path.string(), 16, 2, tracer);
        const RenderResult plain = render(scene("Material \"diffuse\" \"rgb reflectance\" [1 1 1]"), dir.path.string(), 16, 2, tracer);
        EXPECT_EQ(half.image.rgb, plain.image.rgb);
    }
    EXPECT_NE(errorOf(scene("Material \"diffuse\" \"string normalmap\" \"missing.png\""), dir.path.string(), true)
                  .find("missing.png"),
              std::string::npos);
    // pbrt-v4 refuses a grey normal map, and reads a mix's (which it does not use): an unreadable one is an error.
    writePng8(dir.file("grey.png"), 2, 2, 200);
    png_image grey{};
    grey.version = PNG_IMAGE_VERSION;
    grey.width = grey.height = 2;
    grey.format = PNG_FORMAT_GRAY;
    const std::uint8_t px[4] = {200, 200, 200, 200};
    ASSERT_TRUE(png_image_write_to_file(&grey, dir.file("grey.png").c_str(), 0, px, 0, nullptr));
    const std::string greyError = errorOf(scene("Material \"diffuse\" \"string normalmap\" \"grey.png\""), dir.path.string(), true);
    EXPECT_NE(greyError.find("grey.png\" is grey: a normal map needs R, G and B"), std::string::npos) << greyError;
    EXPECT_NE(greyError.find("scene.pbrt:7:20: the material's \"normalmap\""), std::string::npos) << greyError;
    const std::string mixError = errorOf(scene("MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n"
                                               "Material \"mix\" \"string materials\" [\"a\" \"a\"] \"string normalmap\" \"nosuch.exr\""),
                                         dir.path.string(), true);
    EXPECT_NE(mixError.find("nosuch.exr"), std::string::npos) << mixError;
}

// On a sphere: a unit sphere seen by an orthographic camera along −x (image
// right = −y, up = +z) under a distant light, evaluated at exact image points,
// so each point's hit p (and outward normal p) is known in closed form. A constant normal map gives the
// normal a·x + b·y + c·p with x the direction of growing u (east, (−y, x, 0)
// normalised) and y = p × x; a displacement d = k·v (v = 1 − θ/π) gives the
// normal of the surface of revolution of radius R(θ) = 1 + d: R·e_r − R'·e_θ,
// R' = −k/π, e_θ = (z x/ρ, z y/ρ, −ρ) (the slope of the displaced surface, not
// pbrt's formula).
TEST(TracerTexture, NormalMapAndBumpOnASphereFollowItsParameterization) {
    test::TempDir dir("kdar-sphere-maps");
    const glm::dvec3 local = glm::normalize(glm::dvec3(-0.35, 0.25, 0.9));
    const glm::dvec3 code = local * 0.5 + 0.5;
    writeTexture(dir.file("n.exr"), 1, 1, {float(code.x), float(code.y), float(code.z)});
    const float h = 0.25f;  // the ramp: d = 0 at v <= 0.25, h at v >= 0.75 (first row at v = 1), k = 2h between
    writeTexture(dir.file("ramp.exr"), 1, 2, {h, h, h, 0.0f, 0.0f, 0.0f});
    const double k = 2.0 * h;
    const glm::dvec3 l = glm::normalize(glm::dvec3(1.0, 0.3, 0.2));
    auto scene = [&](const std::string& material) {
        return "LookAt 5 0 0  0 0 0  0 0 1\nCamera \"orthographic\"\n"
               "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\nWorldBegin\n"
               "LightSource \"distant\" \"point3 from\" [1 0.3 0.2] \"point3 to\" [0 0 0] \"rgb L\" [1 1 1]\n"
               "Texture \"ramp\" \"float\" \"imagemap\" \"string filename\" \"ramp.exr\" \"string wrap\" \"clamp\"\n" +
               material + "\nShape \"sphere\"\n";
    };
    struct Case {
        const char* material;
        int mapped;  // 0: plain, 1: normal map, 2: bump
    };
    const Case cases[] = {{"Material \"diffuse\" \"rgb reflectance\" [1 1 1]", 0},
                          {"Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"string normalmap\" \"n.exr\"", 1},
                          {"Material \"diffuse\" \"rgb reflectance\" [1 1 1] \"texture displacement\" \"ramp\"", 2}};
    for (TracerKind tracer : kTracers)
        for (const Case& c : cases) {
            const Scene sc = parseSceneString(scene(c.material), dir.file("scene.pbrt"));
            EXPECT_TRUE(sc.approximations.empty()) << sc.approximations.front();
            const auto f = makeSceneIntegrand(sc, deriveRenderSpace(sc), tracer, 16, 16, 1);
            ASSERT_EQ(f->space().D(), 2);
            int checked = 0, differs = 0;
            for (double sx = -0.8; sx <= 0.8; sx += 0.1)
                for (double sy = -0.6; sy <= 0.6; sy += 0.1) {  // v in (0.29, 0.71): the ramp's linear part
                    if (sx * sx + sy * sy > 0.9) continue;
                    const glm::dvec3 p(std::sqrt(1.0 - sx * sx - sy * sy), -sx, sy);
                    const double rho = std::hypot(p.x, p.y);
                    if (rho < 0.1) continue;
                    const glm::dvec3 east = glm::dvec3(-p.y, p.x, 0.0) / rho;
                    glm::dvec3 n = p;
                    if (c.mapped == 1) n = glm::normalize(east * local.x + glm::cross(p, east) * local.y + p * local.z);
                    if (c.mapped == 2) {
                        const double theta = std::acos(p.z), v = 1.0 - theta / M_PI;
                        const double R = 1.0 + k * (v - 0.25);
                        const glm::dvec3 eTheta(p.z * p.x / rho, p.z * p.y / rho, -rho);
                        n = glm::normalize(p * R + eTheta * (k / M_PI));
                    }
                    if (glm::dot(p, l) < 0.05 || glm::dot(n, l) < 0.05 || n.x < 0.05) continue;
                    // Image point: screen x = −1 + 2px, y = 1 − 2py.
                    const float pt[2] = {float((sx + 1.0) / 2.0), float((1.0 - sy) / 2.0)};
                    SampleValue out{};
                    f->evaluate(pt, 1, &out);
                    const double want = glm::dot(n, l) / M_PI;
                    EXPECT_NEAR(out.rgb[1], want, 1e-3 * want) << c.material << " at " << sx << " " << sy;
                    differs += std::abs(want - glm::dot(p, l) / M_PI) > 0.01 * want ? 1 : 0;
                    ++checked;
                }
            EXPECT_GT(checked, 60);
            if (c.mapped != 0) {
                EXPECT_GT(differs, checked / 2) << "the map changes the image";
            }
        }
}

// pbrt-v4's sphere parameterization: u = φ/2π (φ = atan2(y, x) in [0, 2π)),
// v = 1 − θ/π, θ from +z: against the C library's atan2 and acos.
TEST(TracerTexture, SphereUvIsPbrtsParameterization) {
    std::mt19937 rng(5);
    std::normal_distribution<float> N(0.0f, 1.0f);
    for (int i = 0; i < 100000; ++i) {
        glm::vec3 p(N(rng), N(rng), N(rng));
        if (i < 6) {  // the six axis directions first: the octants' edges
            p = glm::vec3(0.0f);
            p[i % 3] = i < 3 ? 1.0f : -1.0f;
        }
        const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
        if (!(r > 0.0)) continue;
        double phi = std::atan2(double(p.y), double(p.x));
        if (phi < 0.0) phi += 2.0 * M_PI;
        const double u = phi / (2.0 * M_PI), v = 1.0 - std::acos(std::clamp(p.z / r, -1.0, 1.0)) / M_PI;
        const glm::vec2 got = shader::trSphereUv(p);
        const double du = std::min(std::abs(got.x - u), 1.0 - std::abs(got.x - u));  // u wraps at φ = 0
        // The polynomial is 4.07e-6 quarter turns off at 0: 1e-6 in u, 2e-6 in v.
        ASSERT_LT(du, 3e-6) << p.x << " " << p.y << " " << p.z;
        ASSERT_NEAR(got.y, v, 3e-6) << p.x << " " << p.y << " " << p.z;
        ASSERT_GE(got.x, 0.0f);
        ASSERT_LT(got.x, 1.0f);
    }
}

std::string errorOf(const std::string& text, const std::string& dir, bool render = true) {
    try {
        const Scene scene = parseSceneString(text, dir + "/scene.pbrt");
        if (render) (void)makeSceneIntegrand(scene, deriveRenderSpace(scene), TracerKind::Shared, 4, 4, 1);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(TracerTexture, BadTexturesAreErrorsNamingWhatAndWhere) {
    test::TempDir dir("kdar-tex");
    const std::string d = dir.path.string();
    std::FILE* f = std::fopen(dir.file("pic.jpg").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("not really a jpeg", f);
    std::fclose(f);
    f = std::fopen(dir.file("broken.png").c_str(), "w");
    std::fputs("not a png", f);
    std::fclose(f);
    const std::string head = "WorldBegin\nLightSource \"point\"\n";
    auto expectIn = [](const std::string& msg, std::initializer_list<const char*> parts) {
        for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    };
    expectIn(errorOf(head + "Texture \"wood\" \"spectrum\" \"constant\"\nMaterial \"diffuse\" \"texture reflectance\" "
                            "\"wod\"\nShape \"sphere\"\n",
                     d),
             {"scene.pbrt:4:", "no spectrum texture named \"wod\"", "did you mean 'wood'"});
    expectIn(errorOf(head + "Texture \"f\" \"float\" \"constant\"\nMaterial \"diffuse\" \"texture reflectance\" \"f\"\n", d),
             {"scene.pbrt:4:", "there is a float texture of that name"});
    expectIn(errorOf(head + "Texture \"f\" \"float\" \"constant\"\nMaterial \"coateddiffuse\" \"texture albedo\" \"f\"\n",
                     d),
             {"scene.pbrt:4:", "'albedo' is a texture reference", "reflectance, transmittance, roughness"});
    expectIn(errorOf(head + "Texture \"p\" \"spectrum\" \"imagemap\" \"string filename\" \"pic.jpg\"\n"
                            "Material \"diffuse\" \"texture reflectance\" \"p\"\nShape \"sphere\"\n",
                     d),
             {"scene.pbrt:3:", "Texture \"p\"", "pic.jpg", "kdar reads .exr and .png textures"});
    expectIn(errorOf(head + "Texture \"p\" \"spectrum\" \"imagemap\" \"string filename\" \"broken.png\"\n"
                            "Material \"diffuse\" \"texture reflectance\" \"p\"\nShape \"sphere\"\n",
                     d),
             {"scene.pbrt:3:", "broken.png", "cannot be decoded as PNG", "no PNG signature"});
    expectIn(errorOf(head + "Texture \"p\" \"spectrum\" \"imagemap\" \"string filename\" \"missing.exr\"\n"
                            "Material \"diffuse\" \"texture reflectance\" \"p\"\nShape \"sphere\"\n",
                     d),
             {"scene.pbrt:3:", "missing.exr"});
    expectIn(errorOf(head + "Texture \"p\" \"spectrum\" \"imagemap\" \"string filename\" \"a.exr\" \"string wrap\" "
                            "\"mirror\"\n",
                     d),
             {"scene.pbrt:3:", "unknown wrap mode \"mirror\""});
    expectIn(errorOf(head + "Texture \"p\" \"spectrum\" \"imagemap\" \"string filename\" \"a.exr\" \"string mapping\" "
                            "\"sphercal\"\n",
                     d),
             {"scene.pbrt:3:", "unknown mapping \"sphercal\"", "did you mean 'spherical'"});
    // A chain of mixes of 10 textures and values: more than the 8 registers.
    std::string chain = head + "Texture \"t0\" \"spectrum\" \"constant\"\n";
    for (int i = 1; i <= 3; ++i)
        chain += "Texture \"t" + std::to_string(i) + "\" \"spectrum\" \"mix\" \"texture tex1\" \"t" +
                 std::to_string(i - 1) + "\"\n";
    expectIn(errorOf(chain + "Material \"diffuse\" \"texture reflectance\" \"t3\"\n", d),
             {"scene.pbrt:7:", "texture \"t3\" has 10 parts", "at most 8"});
    // Texture coordinates must match the vertices.
    expectIn(errorOf(head + "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"point2 uv\" [0 0 1 0]\n", d),
             {"scene.pbrt:3:", "'uv' has 2 (u, v) pairs for 3 vertices"});
}

}  // namespace
}  // namespace kdar
