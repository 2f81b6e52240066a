// rng_test.cpp — the counter-based RNG (shaders/rng.h) against known distributions.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cpu_reference/glsl_shim.h"
namespace kdar::shader {
using namespace kdar::glsl;
#include "shaders/rng.h"
}  // namespace kdar::shader

using namespace kdar::shader;

TEST(Rng, UnitFloatsAreInHalfOpenInterval) {
    EXPECT_EQ(rngToUnitFloat(0u), 0.0f);
    EXPECT_LT(rngToUnitFloat(0xFFFFFFFFu), 1.0f);
    EXPECT_EQ(rngToUnitFloat(0xFFFFFFFFu), 1.0f - 1.0f / 16777216.0f);
}

TEST(Rng, UniformByChiSquare) {
    // 64 buckets, 640k draws: chi-square with 63 dof has mean 63, sd ~11.2.
    const int buckets = 64, n = 640000;
    std::vector<int> count(buckets, 0);
    for (int i = 0; i < n; ++i) count[int(rngFloat(7u, 3u, uint(i), RNG_SAMPLE_DIM) * buckets)]++;
    double expected = double(n) / buckets, chi2 = 0.0;
    for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
    EXPECT_LT(chi2, 63.0 + 5.0 * 11.2);
    EXPECT_GT(chi2, 63.0 - 5.0 * 11.2);
}

TEST(Rng, PurposesStreamsAndSeedsAreUncorrelated) {
    // Pearson correlation of neighbouring keys must be ~0 (|r| < 5/sqrt(n)).
    const int n = 200000;
    auto corr = [&](auto a, auto b) {
        double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
        for (int i = 0; i < n; ++i) {
            double x = a(i), y = b(i);
            sa += x; sb += y; saa += x * x; sbb += y * y; sab += x * y;
        }
        double cov = sab / n - sa / n * sb / n;
        return cov / std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
    };
    double bound = 5.0 / std::sqrt(double(n));
    EXPECT_LT(std::abs(corr([](int i) { return rngFloat(1u, 0u, uint(i), RNG_SAMPLE_DIM); },
                            [](int i) { return rngFloat(1u, 0u, uint(i), RNG_SAMPLE_DIM + 1u); })), bound);
    EXPECT_LT(std::abs(corr([](int i) { return rngFloat(1u, 0u, uint(i), RNG_DART); },
                            [](int i) { return rngFloat(1u, 1u, uint(i), RNG_DART); })), bound);
    EXPECT_LT(std::abs(corr([](int i) { return rngFloat(1u, 0u, uint(i), RNG_LIGHT_PICK); },
                            [](int i) { return rngFloat(2u, 0u, uint(i), RNG_LIGHT_PICK); })), bound);
    EXPECT_LT(std::abs(corr([](int i) { return rngFloat(1u, 0u, uint(i), RNG_SEEDING); },
                            [](int i) { return rngFloat(1u, 0u, uint(i + 1), RNG_SEEDING); })), bound);
}

TEST(Rng, PureFunctionOfItsKey) {
    // Same key, same bits, whatever was computed in between.
    uint a = rngUint(42u, 5u, 9u, RNG_DART);
    for (int i = 0; i < 1000; ++i) (void)rngUint(uint(i), 1u, 2u, 3u);
    EXPECT_EQ(a, rngUint(42u, 5u, 9u, RNG_DART));
    EXPECT_NE(a, rngUint(43u, 5u, 9u, RNG_DART));
}
