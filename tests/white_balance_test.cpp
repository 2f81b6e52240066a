// white_balance_test.cpp — pbrt-v4's Film "whitebalance" with the default
// cie1931 sensor (cie.h daylight, whiteBalanceRgb; applied to the finished image
// in render_job.cpp). Expectations: von Kries adaptation maps the source white
// onto the target white (the defining property); Bradford's D50 → D65 matrix as
// published (Lindbloom, "Chromatic Adaptation"); and a rendered sky of the
// balanced colour temperature comes out white.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "kdar/error.h"
#include "kdar/render_job.h"
#include "scene/cie.h"
#include "temp_dir.h"

namespace kdar {
namespace {

using pbrt::daylight;
using pbrt::illuminantRgb;
using pbrt::whiteBalanceRgb;

// XYZ → linear sRGB of IEC 61966-2-1, row-major, written out here.
const double kRgbFromXyz[3][3] = {
    {3.2404542, -1.5371385, -0.4985314}, {-0.9692660, 1.8760108, 0.0415560}, {0.0556434, -0.2040259, 1.0572252}};
const double kXyzFromRgb[3][3] = {
    {0.4124564, 0.3575761, 0.1804375}, {0.2126729, 0.7151522, 0.0721750}, {0.0193339, 0.1191920, 0.9503041}};

TEST(WhiteBalance, TheBalancedTemperaturesWhiteBecomesSrgbsWhite) {
    const glm::vec3 d65 = illuminantRgb(*pbrt::standardIlluminant("stdillum-D65"));
    EXPECT_NEAR(d65.x, 1.0f, 1e-3f);
    EXPECT_NEAR(d65.y, 1.0f, 1e-3f);
    EXPECT_NEAR(d65.z, 1.0f, 1e-3f);
    // Blackbodies below 4000 K, the daylight locus above (pbrt-v4's rule).
    for (double kelvin : {1500.0, 2700.0, 3900.0, 4100.0, 5000.0, 6500.0, 9300.0, 25000.0}) {
        const glm::vec3 white = illuminantRgb(daylight(kelvin));
        const glm::dvec3 balanced = whiteBalanceRgb(kelvin) * glm::dvec3(white);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(balanced[c], d65[c], 2e-6) << kelvin << " K, channel " << c;
        // Not the identity: a warm or cool white is moved (except near 6500 K).
        if (kelvin < 6000.0) {
            EXPECT_GT(white.x - white.z, 0.05f) << kelvin;
        }
        if (kelvin > 7000.0) {
            EXPECT_LT(white.x - white.z, -0.05f) << kelvin;
        }
    }
    // D(6500) is D65 (6500 K on the old radiation constant): close to no balance.
    const glm::dmat3 m = whiteBalanceRgb(6500.0);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(m[c][r], c == r ? 1.0 : 0.0, 2e-3) << c << r;
}

TEST(WhiteBalance, FromD50IsBradfordsPublishedMatrixInXyz) {
    // Lindbloom's Bradford adaptation D50 → D65, XYZ, row-major.
    const double want[3][3] = {{0.9555766, -0.0230393, 0.0631636},
                               {-0.0282895, 1.0099416, 0.0210077},
                               {0.0122982, -0.0204830, 1.3299098}};
    // pbrt's D(5000) is D50 to 1e-4 in xy (CCT 5002.8 K, as the CIE's D50).
    const glm::dmat3 rgb = whiteBalanceRgb(5000.0);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double xyz = 0.0;  // (XYZ from RGB) · rgb · (RGB from XYZ), glm's m[column][row]
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) xyz += kXyzFromRgb[i][a] * rgb[b][a] * kRgbFromXyz[b][j];
            EXPECT_NEAR(xyz, want[i][j], 1.5e-3) << i << " " << j;
        }
}

RenderOutcome renderSky(const test::TempDir& dir, const std::string& film, const std::string& sky) {
    const std::string path = dir.file("wb.pbrt");
    std::ofstream(path) << "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\"\n"
                           "Film \"rgb\" \"integer xresolution\" 4 \"integer yresolution\" 4 " + film + "\n"
                           "WorldBegin\nLightSource \"infinite\" " + sky + "\n";
    RenderJob job;
    job.scenePath = path;
    job.sampler = SamplerKind::Random;
    job.device = DeviceChoice::Cpu;
    job.spp = 1;
    return renderScene(job);
}

TEST(WhiteBalance, ARenderedSkyOfTheBalancedTemperatureComesOutWhite) {
    test::TempDir dir("kdar-wb");
    // A 3000 K balance is a blackbody of 3000 · 1.4388 / 1.4380 K (pbrt's CCT).
    const std::string sky = "\"blackbody L\" [3001.669]";
    const RenderOutcome plain = renderSky(dir, "", sky);
    const RenderOutcome balanced = renderSky(dir, "\"float whitebalance\" 3000", sky);
    EXPECT_TRUE(balanced.approximations.empty()) << balanced.approximations.front();
    const float* p = plain.result.image.rgb.data();
    const float* b = balanced.result.image.rgb.data();
    EXPECT_GT(p[0] - p[2], 0.5f);  // unbalanced: orange
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c], 1.0f, 2e-3f) << c;
    // Every pixel alike, and luminance kept (von Kries maps Y = 1 to Y = 1).
    for (size_t i = 0; i < balanced.result.image.rgb.size(); ++i) EXPECT_EQ(b[i], b[i % 3]);
    const double Y = kXyzFromRgb[1][0] * b[0] + kXyzFromRgb[1][1] * b[1] + kXyzFromRgb[1][2] * b[2];
    EXPECT_NEAR(Y, 1.0, 1e-3);
}

TEST(WhiteBalance, ATemperatureOutsideTheBlackbodysRangeOrAnUnknownSensorIsAnErrorAtTheParameter) {
    test::TempDir dir("kdar-wb");
    auto errorOf = [&](const std::string& film) {
        try {
            renderSky(dir, film, "\"rgb L\" [1 1 1]");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    for (const char* t : {"1", "99", "-1", "2e6"}) {
        const std::string e = errorOf(std::string("\"float whitebalance\" ") + t);
        EXPECT_NE(e.find("wb.pbrt:3:"), std::string::npos) << e;
        EXPECT_NE(e.find("100 … 1e6 kelvin"), std::string::npos) << e;
    }
    EXPECT_EQ(errorOf("\"float whitebalance\" 100"), "(no error)");
    // pbrt-v4 refuses a sensor it does not know; a typo gets a suggestion.
    const std::string typo = errorOf("\"string sensor\" \"cie1932\"");
    EXPECT_NE(typo.find("unknown sensor \"cie1932\" (did you mean 'cie1931'?)"), std::string::npos) << typo;
}

}  // namespace
}  // namespace kdar
