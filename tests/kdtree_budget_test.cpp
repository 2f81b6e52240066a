// kdtree_budget_test.cpp — Eq. 1 sizing and Eq. 9 budgets (host/sampler/budget.h).
#include <gtest/gtest.h>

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
    InitialSizing a = initialSizing(262144, 3, 0.5, std::size_t(256) << 20, 512, 150);
    EXPECT_EQ(a.NDelta, 1u);
    EXPECT_EQ(a.NI, 2622u);  // 512 < 1 % of NT
    InitialSizing b = initialSizing(262144, 7, 1.0, 1 << 20, 512, 150);  // tiny memory: many subspaces
    EXPECT_EQ(b.NI, uint64_t(0.05 * 262144));
    InitialSizing c = initialSizing(10, 2, 0.5, 1 << 20, 512, 150);
    EXPECT_EQ(c.NI, 1u);
}
