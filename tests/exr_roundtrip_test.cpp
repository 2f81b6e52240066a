// exr_roundtrip_test.cpp — writeExr/readExr: Float is bit-exact, Half is the
// nearest half, AOVs stay FLOAT, metadata round trips, bad files throw.
#include <gtest/gtest.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <half.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::TempDir;
namespace fs = std::filesystem;

namespace {


uint32_t bits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

// Finite normal floats over the whole exponent range, both signs, plus specials.
std::vector<float> awkwardFloats(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<float> v(n);
    for (auto& f : v) {
        uint32_t u = (rng() & 0x807FFFFFu) | ((1u + rng() % 254u) << 23);  // exponent 1..254
        std::memcpy(&f, &u, 4);
    }
    const float specials[] = {0.0f, -0.0f, FLT_MAX, -FLT_MAX, FLT_MIN, -FLT_MIN,
                              1.0f, 1e30f, 1.17549449e-38f, std::numeric_limits<float>::infinity()};
    for (size_t i = 0; i < std::size(specials) && i < n; ++i) v[i] = specials[i];
    return v;
}

Image randomImage(int w, int h, uint32_t seed) {
    Image img(w, h);
    img.rgb = awkwardFloats(img.rgb.size(), seed);
    return img;
}

}  // namespace

TEST(ExrRoundTrip, FloatIsBitExact) {
    TempDir dir("kdar-exr-rt");
    Image img = randomImage(13, 7, 1);
    writeExr(dir.file("a.exr"), img);
    Image back = readExr(dir.file("a.exr"));
    ASSERT_EQ(back.width, 13);
    ASSERT_EQ(back.height, 7);
    ASSERT_EQ(back.rgb.size(), img.rgb.size());
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        ASSERT_EQ(bits(back.rgb[i]), bits(img.rgb[i])) << "value " << i << " = " << img.rgb[i];
    }
    EXPECT_TRUE(back.aovs.empty());
}

TEST(ExrRoundTrip, PixelOrderIsRowMajorTopRowFirst) {
    TempDir dir("kdar-exr-rt");
    Image img(3, 2);
    for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = float(i);
    writeExr(dir.file("o.exr"), img);
    Image back = readExr(dir.file("o.exr"));
    EXPECT_EQ(back.rgb, img.rgb);
}

TEST(ExrRoundTrip, HalfIsNearestHalfAndChannelTypesAreRight) {
    TempDir dir("kdar-exr-rt");
    Image img(9, 5);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
    for (auto& v : img.rgb) v = u(rng);
    img.rgb[0] = 0.0f;
    img.rgb[1] = 1e-3f;
    img.rgb[2] = 0.1f;
    img.aov("spp") = std::vector<float>(img.pixelCount(), 0.1f);  // not a half value
    writeExr(dir.file("h.exr"), img, ExrPixelType::Half);

    Imf::InputFile raw(dir.file("h.exr").c_str());
    const Imf::ChannelList& ch = raw.header().channels();
    ASSERT_NE(ch.findChannel("R"), nullptr);
    EXPECT_EQ(ch.findChannel("R")->type, Imf::HALF);
    EXPECT_EQ(ch.findChannel("B")->type, Imf::HALF);
    ASSERT_NE(ch.findChannel("spp"), nullptr);
    EXPECT_EQ(ch.findChannel("spp")->type, Imf::FLOAT);

    Image back = readExr(dir.file("h.exr"));
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        const float want = float(Imath::half(img.rgb[i]));
        ASSERT_EQ(back.rgb[i], want) << "value " << i;
        ASSERT_LE(std::fabs(back.rgb[i] - img.rgb[i]), std::fabs(img.rgb[i]) * 0x1p-11f);
    }
    EXPECT_EQ(bits(back.aovs.at("spp")[4]), bits(0.1f));  // AOVs stay float
}

TEST(ExrRoundTrip, AovsAndMetadataRoundTrip) {
    TempDir dir("kdar-exr-rt");
    Image img = randomImage(6, 4, 3);
    const char* names[] = {"spp", "weight", "subspace", "error"};
    uint32_t seed = 10;
    for (const char* n : names) img.aov(n) = awkwardFloats(img.pixelCount(), seed++);
    ExrMetadata meta = {{"kdar:sampler", "kdtree"}, {"kdar:scene", "scenes/dof.pbrt"},
                        {"kdar:spp", "16"}};
    writeExr(dir.file("m.exr"), img, ExrPixelType::Float, meta);

    ExrMetadata got;
    Image back = readExr(dir.file("m.exr"), &got);
    ASSERT_EQ(back.aovs.size(), 4u);
    for (const char* n : names) {
        ASSERT_TRUE(back.aovs.count(n)) << n;
        const auto& a = img.aovs.at(n);
        const auto& b = back.aovs.at(n);
        ASSERT_EQ(a.size(), b.size());
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0) << n;
    }
    for (const auto& [k, v] : meta) {
        ASSERT_TRUE(got.count(k)) << k;
        EXPECT_EQ(got.at(k), v);
    }
}

TEST(ExrRoundTrip, MetadataKeyClashingWithStandardAttributeThrows) {
    TempDir dir("kdar-exr-rt");
    Image img(2, 2);
    EXPECT_THROW(writeExr(dir.file("c.exr"), img, ExrPixelType::Float, {{"compression", "x"}}),
                 Error);
    EXPECT_THROW(writeExr(dir.file("c.exr"), img, ExrPixelType::Float, {{"", "x"}}), Error);
    EXPECT_FALSE(fs::exists(dir.file("c.exr")));
}

TEST(ExrRead, MissingFileThrowsNamingThePath) {
    TempDir dir("kdar-exr-rt");
    const std::string p = dir.file("missing.exr");
    try {
        readExr(p);
        FAIL() << "no throw";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
}

TEST(ExrRead, TextFileThrowsNamingThePath) {
    TempDir dir("kdar-exr-rt");
    const std::string p = dir.file("notes.exr");
    std::ofstream(p) << "this is not an image\n";
    try {
        readExr(p);
        FAIL() << "no throw";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not an OpenEXR file"), std::string::npos);
    }
}

TEST(ExrRead, TruncatedFileThrowsNamingThePath) {
    TempDir dir("kdar-exr-rt");
    const std::string p = dir.file("cut.exr");
    writeExr(p, randomImage(32, 32, 4));
    fs::resize_file(p, fs::file_size(p) / 2);
    try {
        readExr(p);
        FAIL() << "no throw";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
}

TEST(ExrRead, DirectoryThrows) {
    TempDir dir("kdar-exr-rt");
    EXPECT_THROW(readExr(dir.path.string()), Error);
}
