// kdtree_budget_test.cpp — Eq. 1 sizing and Eq. 9 budgets (host/sampler/budget.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "sampler/budget.h"

using namespace kdar::sampler;

TEST(KdBudget, SumsExactlyAndNeverNegative) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 300; ++trial) {
        int m = 1 + int(rng() % 40);
        std::vector<double> err(m), vol(m);
        std::vector<uint64_t> n(m);
        for (int i = 0; i < m; ++i) {
            err[i] = (rng() % 4 == 0) ? 0.0 : std::ldexp(double(rng() % 1000 + 1), -int(rng() % 60));
            vol[i] = double(rng() % 100 + 1);
            n[i] = rng() % 600;
        }
        uint64_t NI = std::accumulate(n.begin(), n.end(), uint64_t(0));
        uint64_t NT = NI + rng() % 100000;
        std::vector<uint64_t> B = computeBudgets(err, vol, n, NT);
        ASSERT_EQ(B.size(), size_t(m));
        EXPECT_EQ(std::accumulate(B.begin(), B.end(), uint64_t(0)), NT - NI) << "trial " << trial;
    }
}

TEST(KdBudget, AllZeroErrorsSpreadByVolume) {
    std::vector<uint64_t> B = computeBudgets({0, 0, 0}, {1, 2, 1}, {0, 0, 0}, 400);
    EXPECT_EQ(B, (std::vector<uint64_t>{100, 200, 100}));
}

TEST(KdBudget, SingleSubspaceGetsEverything) {
    std::vector<uint64_t> B = computeBudgets({0.3}, {1}, {37}, 1000);
    EXPECT_EQ(B, (std::vector<uint64_t>{963}));
}

TEST(KdBudget, ProportionalToErrorAndClampedAtZero) {
    // Shares 0.75/0.25 of NT=1000 minus 50 held each: 700 and 200.
    EXPECT_EQ(computeBudgets({3, 1}, {1, 1}, {50, 50}, 1000), (std::vector<uint64_t>{700, 200}));
    // A subspace holding more than its share gets 0, the rest goes elsewhere.
    std::vector<uint64_t> B = computeBudgets({1, 1000}, {1, 1}, {500, 0}, 2000);
    EXPECT_EQ(B[0], 0u);
    EXPECT_EQ(B[1], 1500u);
}

TEST(KdBudget, InitialSizingClampsToOneToFivePercent) {
    InitialSizing a = initialSizing(262144, 3, 0.0, std::size_t(256) << 20, 512, 150);
    EXPECT_EQ(a.NDelta, 1u);
    EXPECT_EQ(a.NI, 2622u);  // 512 < 1 % of NT
    InitialSizing b = initialSizing(262144, 7, 1.0, 4 << 20, 512, 150);  // small memory: many subspaces
    EXPECT_EQ(b.NI, uint64_t(0.05 * 262144));
    InitialSizing c = initialSizing(10, 2, 0.5, 1 << 20, 512, 150);
    EXPECT_EQ(c.NI, 1u);
}

TEST(KdBudget, OmegaPlacesNIInTheBandAtTheDefaultMemory) {
    // 320x240 at 16 spp, D = 7, 256 MiB: Eq. 1 alone gives NΔ·UΩ far below 1 %.
    const uint64_t NT = 320ull * 240 * 16;
    const InitialSizing lo = initialSizing(NT, 7, 0.0, std::size_t(256) << 20, 512, 150);
    const InitialSizing mid = initialSizing(NT, 7, 0.5, std::size_t(256) << 20, 512, 150);
    const InitialSizing hi = initialSizing(NT, 7, 1.0, std::size_t(256) << 20, 512, 150);
    EXPECT_EQ(lo.NI, uint64_t(std::ceil(0.01 * double(NT))));
    EXPECT_EQ(mid.NI, uint64_t(0.03 * double(NT)));
    EXPECT_EQ(hi.NI, uint64_t(std::floor(0.05 * double(NT))));
    // A small --mem: Eq. 1's subspaces need more than the band's lower end.
    const InitialSizing small = initialSizing(NT, 7, 0.0, std::size_t(4) << 20, 512, 150);
    EXPECT_GE(small.NI, lo.NI);
}

// Stage 1 is one tree: NI never exceeds what --mem holds (Mc) nor 2^30, however
// large NT is (64x64 at spp 2^31 - 1 asked for 4.4e11 samples, truncated to 32 bits).
TEST(KdBudget, StageOneFitsTheMemoryBudgetAtHugeSampleCounts) {
    const uint64_t NT = 64ull * 64 * 2147483647ull;
    const InitialSizing s = initialSizing(NT, 7, 0.5, std::size_t(256) << 20, 512, 150);
    EXPECT_EQ(s.NI, (uint64_t(256) << 20) / 150);  // ⌊Mc⌋, far below 1 % of NT
    // 1 MiB holds 6990 samples of 150 B: below the band's 5 % of 262144.
    EXPECT_EQ(initialSizing(262144, 7, 1.0, 1 << 20, 512, 150).NI, (uint64_t(1) << 20) / 150);
    // A memory budget beyond 2^30 samples: capped at 2^30.
    EXPECT_EQ(initialSizing(NT, 2, 0.5, std::size_t(1) << 40, 512, 150).NI, kMaxStage1Samples);
}

TEST(KdBudget, MinimumRaisesSmallBudgetsAndKeepsTheTotal) {
    const std::vector<uint64_t> B = applyMinimum({1000, 10, 0, 590}, {100, 100, 100, 100});
    EXPECT_EQ(std::accumulate(B.begin(), B.end(), uint64_t(0)), 1600u);
    for (uint64_t b : B) EXPECT_GE(b, 100u);
    EXPECT_GT(B[0], B[3]);  // the raise came from the parts above the minimum, in proportion
    // Minima above the total: the total is split in proportion to them.
    const std::vector<uint64_t> C = applyMinimum({50, 50}, {300, 100});
    EXPECT_EQ(C, (std::vector<uint64_t>{75, 25}));
}
