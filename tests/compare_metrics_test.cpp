// compare_metrics_test.cpp — MSE, relMSE, PSNR and bitwise identity of
// compareImages, its text/JSON forms, and compareFiles on EXRs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "film/compare.h"
#include "film/exr_io.h"
#include "kdar/error.h"

using namespace kdar;
namespace fs = std::filesystem;

namespace {

Image constant(int w, int h, float v) {
    Image img(w, h);
    for (auto& x : img.rgb) x = v;
    return img;
}

Image noise(int w, int h, uint32_t seed) {
    Image img(w, h);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 4.0f);
    for (auto& x : img.rgb) x = u(rng);
    for (auto& x : img.aov("spp")) x = float(rng() % 64);
    return img;
}

}  // namespace

TEST(Compare, IdenticalImages) {
    Image a = noise(8, 6, 1);
    CompareResult r = compareImages(a, a);
    EXPECT_TRUE(r.identical);
    EXPECT_EQ(r.mse, 0.0);
    EXPECT_EQ(r.relMse, 0.0);
    EXPECT_TRUE(std::isinf(r.psnr) && r.psnr > 0);
    EXPECT_EQ(r.differingPixels, 0u);
    EXPECT_EQ(r.maxAbsDiff, 0.0);
    EXPECT_EQ(r.width, 8);
    EXPECT_EQ(r.height, 6);
    EXPECT_NE(formatCompare(r).find("bitwise identical: yes"), std::string::npos);
    EXPECT_NE(formatCompare(r).find("PSNR: inf dB"), std::string::npos);
    EXPECT_NE(compareJson(r).find("\"psnr\":null"), std::string::npos) << compareJson(r);
    EXPECT_NE(compareJson(r).find("\"identical\":true"), std::string::npos);
}

TEST(Compare, ExactOffsetGivesClosedFormMetrics) {
    // 0.125 is exact in float, so every difference is exactly 0.125.
    Image ref = constant(7, 5, 0.5f), test = constant(7, 5, 0.625f);
    CompareResult r = compareImages(test, ref);
    EXPECT_NEAR(r.mse, 0.015625, 1e-12);
    EXPECT_NEAR(r.relMse, 0.015625 / (0.25 + 0.01), 1e-12);
    EXPECT_NEAR(r.psnr, 10.0 * std::log10(64.0), 1e-9);
    EXPECT_EQ(r.maxAbsDiff, 0.125);
    EXPECT_EQ(r.differingPixels, 35u);
    EXPECT_FALSE(r.identical);
    EXPECT_NE(formatCompare(r).find("bitwise identical: no"), std::string::npos);
}

TEST(Compare, OffsetOfOneTenthGivesMseOfOneHundredth) {
    // 0.1 is not a float: the exact metric is d² with d the stored difference.
    Image ref = constant(4, 4, 0.0f), test = constant(4, 4, 0.1f);
    const double d = double(0.1f);
    CompareResult r = compareImages(test, ref);
    EXPECT_NEAR(r.mse, d * d, 1e-12);
    EXPECT_NEAR(r.mse, 0.01, 1e-9);
    EXPECT_NEAR(r.relMse, d * d / 0.01, 1e-12);
    EXPECT_NEAR(r.psnr, 20.0, 1e-6);
}

TEST(Compare, SignedZeroDiffersBitwiseButNotInMse) {
    Image a = constant(3, 3, 0.0f), b = a;
    b.rgb[4] = -0.0f;
    CompareResult r = compareImages(a, b);
    EXPECT_EQ(r.mse, 0.0);
    EXPECT_EQ(r.differingPixels, 1u);
    EXPECT_FALSE(r.identical);
}

TEST(Compare, AovDifferencesBreakIdentity) {
    Image a = noise(4, 4, 2), b = a;
    b.aovs["spp"][3] += 1.0f;
    EXPECT_FALSE(compareImages(a, b).identical);
    EXPECT_TRUE(compareImages(a, b).sameChannels);
    Image c = a;
    c.aov("weight");
    CompareResult r = compareImages(a, c);
    EXPECT_FALSE(r.identical);
    EXPECT_FALSE(r.sameChannels);
    EXPECT_EQ(r.mse, 0.0);
}

TEST(Compare, NonFiniteValuesAreCountedNotPropagated) {
    Image ref = constant(4, 4, 0.5f), test = constant(4, 4, 0.625f);
    test.rgb[0] = std::numeric_limits<float>::quiet_NaN();
    test.rgb[5] = std::numeric_limits<float>::infinity();
    CompareResult r = compareImages(test, ref);
    EXPECT_EQ(r.nonFiniteValues, 2u);
    EXPECT_NEAR(r.mse, 0.015625, 1e-12);
    EXPECT_FALSE(std::isnan(r.relMse));
    EXPECT_FALSE(std::isnan(r.psnr));
    EXPECT_FALSE(r.identical);

    Image allNan = constant(2, 2, std::numeric_limits<float>::quiet_NaN());
    CompareResult n = compareImages(allNan, constant(2, 2, 1.0f));
    EXPECT_FALSE(std::isnan(n.mse));
    EXPECT_TRUE(std::isinf(n.mse));
    EXPECT_TRUE(std::isinf(n.psnr) && n.psnr < 0);
}

TEST(Compare, SizeMismatchAndBadBuffersThrow) {
    EXPECT_THROW(compareImages(constant(4, 4, 0.f), constant(4, 5, 0.f)), Error);
    EXPECT_THROW(compareImages(constant(4, 4, 0.f), constant(5, 4, 0.f)), Error);
    Image bad = constant(4, 4, 0.f);
    bad.rgb.pop_back();
    EXPECT_THROW(compareImages(bad, constant(4, 4, 0.f)), Error);
}

TEST(Compare, FilesRoundTripAndNameBothFilesOnMismatch) {
    const fs::path dir =
        fs::temp_directory_path() / ("kdar-compare-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string(),
                      c = (dir / "c.exr").string();
    Image img = noise(6, 4, 3);
    writeExr(a, img);
    writeExr(b, img);
    writeExr(c, noise(4, 6, 3));
    EXPECT_TRUE(compareFiles(a, b).identical);
    std::string msg;
    try {
        compareFiles(a, c);
    } catch (const Error& e) {
        msg = e.what();
    }
    EXPECT_NE(msg.find(a), std::string::npos) << msg;
    EXPECT_NE(msg.find(c), std::string::npos) << msg;
    EXPECT_THROW(compareFiles(a, (dir / "missing.exr").string()), Error);
    fs::remove_all(dir);
}
