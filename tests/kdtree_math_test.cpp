// kdtree_math_test.cpp — shaders/kdtree/smath.h against closed forms and std.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "cpu_reference/kdtree/kernels.h"

using namespace kdar::kd;

namespace {
int64_t ulpDiff(float a, float b) {
    int32_t ia, ib;
    std::memcpy(&ia, &a, 4);
    std::memcpy(&ib, &b, 4);
    if (ia < 0) ia = int32_t(0x80000000u) - ia;
    if (ib < 0) ib = int32_t(0x80000000u) - ib;
    return std::llabs(int64_t(ia) - int64_t(ib));
}
}  // namespace

TEST(KdMath, UnitBallVolumesMatchClosedForms) {
    const double pi = 3.14159265358979323846;
    const double closed[8] = {0, 0, pi, 4 * pi / 3, pi * pi / 2, 8 * pi * pi / 15, pi * pi * pi / 6,
                              16 * pi * pi * pi / 105};
    const double gammas[8] = {0, 0, 1.0, 0.75 * std::sqrt(pi), 2.0, 15.0 / 8.0 * std::sqrt(pi), 6.0,
                              105.0 / 16.0 * std::sqrt(pi)};
    for (uint D = 2; D <= 7; ++D) {
        EXPECT_NEAR(kdGammaHalfPlus1(D), gammas[D], 1e-6 * gammas[D]) << "D=" << D;
        EXPECT_NEAR(std::exp2(double(kdLog2UnitBall(D))), closed[D], 2e-6 * closed[D]) << "D=" << D;
    }
}

TEST(KdMath, RadiusFillsVolumeWithBalls) {
    // rho = 1/2: r = rmax/2, and n balls of radius r have total volume vol.
    const double pi = 3.14159265358979323846;
    const double ball[8] = {0, 0, pi, 4 * pi / 3, pi * pi / 2, 8 * pi * pi / 15, pi * pi * pi / 6,
                            16 * pi * pi * pi / 105};
    for (uint D = 2; D <= 7; ++D)
        for (float l2v : {-200.0f, -20.0f, 0.0f, 13.0f})
            for (float n : {1.0f, 8.0f, 512.0f}) {
                double r = std::exp2(double(kdLog2Radius(l2v, n, D, 0.5f)));
                double l2total = std::log2(n * ball[D]) + D * std::log2(r);
                EXPECT_NEAR(l2total, l2v, 1e-4 * (1 + std::abs(l2v))) << D << " " << l2v << " " << n;
            }
}

TEST(KdMath, Log2WithinFourUlpOverSweep) {
    int64_t worst = 0;
    for (float x = 1.2e-38f; x < 3.0e38f; x *= 1.0001731f) {
        float ref = float(std::log2(double(x)));
        float got = kdLog2(x);
        if (std::abs(ref) < 1e-30f) continue;
        worst = std::max(worst, ulpDiff(got, ref));
    }
    for (float x = 0.5f; x < 2.0f; x += 1.0e-5f) {  // near 1, where log2 -> 0
        float ref = float(std::log2(double(x)));
        if (ref == 0.0f) { EXPECT_EQ(kdLog2(x), 0.0f); continue; }
        worst = std::max(worst, ulpDiff(kdLog2(x), ref));
    }
    EXPECT_LE(worst, 4) << "worst ulp " << worst;
    EXPECT_EQ(kdLog2(0.0f), KD_LOG2_ZERO);
    EXPECT_EQ(kdLog2(-1.0f), KD_LOG2_ZERO);
    EXPECT_EQ(kdLog2(8.0f), 3.0f);
}

TEST(KdMath, Exp2WithinFourUlpOverSweep) {
    int64_t worst = 0;
    for (float x = -124.9f; x < 127.4f; x += 0.0013f) {
        float ref = float(std::exp2(double(x)));
        worst = std::max(worst, ulpDiff(kdExp2(x), ref));
    }
    EXPECT_LE(worst, 4) << "worst ulp " << worst;
    EXPECT_EQ(kdExp2(-200.0f), 0.0f);   // flushed, never denormal
    EXPECT_EQ(kdExp2(500.0f), KD_FLT_MAX);
    EXPECT_EQ(kdExp2(3.0f), 8.0f);
}
