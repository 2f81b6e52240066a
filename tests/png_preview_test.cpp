// png_preview_test.cpp — the PNG preview is a valid 8-bit RGB PNG with the
// sRGB tone curve (0.5 linear → 188), read back with libpng.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "film/png_preview.h"
#include "kdar/error.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::TempDir;
namespace fs = std::filesystem;

namespace {


struct Decoded {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;
};

Decoded decode(const std::string& p) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    Decoded d;
    if (!png_image_begin_read_from_file(&image, p.c_str())) {
        ADD_FAILURE() << "libpng: " << image.message;
        return d;
    }
    image.format = PNG_FORMAT_RGB;
    d.width = int(image.width);
    d.height = int(image.height);
    d.rgb.resize(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, d.rgb.data(), 0, nullptr)) {
        ADD_FAILURE() << "libpng: " << image.message;
    }
    return d;
}

}  // namespace

TEST(PngPreview, ToneCurve) {
    EXPECT_EQ(toSrgb8(0.5f), 188);
    EXPECT_EQ(toSrgb8(0.5f),
              std::lround(255.0 * (1.055 * std::pow(0.5, 1.0 / 2.4) - 0.055)));
    EXPECT_EQ(toSrgb8(0.0f), 0);
    EXPECT_EQ(toSrgb8(-3.0f), 0);
    EXPECT_EQ(toSrgb8(1.0f), 255);
    EXPECT_EQ(toSrgb8(7.0f), 255);
    EXPECT_EQ(toSrgb8(std::numeric_limits<float>::infinity()), 255);
    EXPECT_EQ(toSrgb8(std::numeric_limits<float>::quiet_NaN()), 0);
    EXPECT_EQ(toSrgb8(0.002f), 7);  // linear segment: 12.92·0.002·255 = 6.59
}

TEST(PngPreview, WritesValidPngWithSrgbValues) {
    TempDir dir("kdar-png");
    Image img(5, 3);
    for (size_t p = 0; p < img.pixelCount(); ++p) {
        img.rgb[3 * p + 0] = 0.5f;
        img.rgb[3 * p + 1] = 0.0f;
        img.rgb[3 * p + 2] = 2.0f;
    }
    img.rgb[3 * 14 + 1] = 1.0f;  // last pixel: green channel full
    writePngPreview(dir.file("p.png"), img);
    Decoded d = decode(dir.file("p.png"));
    ASSERT_EQ(d.width, 5);
    ASSERT_EQ(d.height, 3);
    ASSERT_EQ(d.rgb.size(), 5u * 3u * 3u);
    for (size_t p = 0; p < 15; ++p) {
        EXPECT_EQ(d.rgb[3 * p + 0], 188) << p;
        EXPECT_EQ(d.rgb[3 * p + 1], p == 14 ? 255 : 0) << p;
        EXPECT_EQ(d.rgb[3 * p + 2], 255) << p;
    }
}

TEST(PngPreview, InconsistentImageThrowsAndWritesNothing) {
    TempDir dir("kdar-png");
    Image img(4, 4);
    img.rgb.resize(5);
    EXPECT_THROW(writePngPreview(dir.file("p.png"), img), Error);
    EXPECT_THROW(writePngPreview(dir.file("q.png"), Image{}), Error);
    EXPECT_TRUE(fs::is_empty(dir.path));
}
