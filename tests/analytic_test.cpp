// analytic_test.cpp — the closed forms of kdar/analytic.h against independent
// computations: the Irwin–Hall CDF, and each case's pixel means against a
// Monte Carlo estimate with 2^20 samples per pixel (within 5 standard errors).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kdar/analytic.h"

using namespace kdar;
using namespace kdar::analytic;

TEST(Analytic, SumOfUniformsMatchesIrwinHallAndTheTriangle) {
    // Two U[0,1): the triangle, P(S <= z) = z²/2 for z <= 1, 1 - (2-z)²/2 above.
    EXPECT_NEAR(probSumOfUniformsIn({1.0, 1.0}, -1.0, 0.5), 0.125, 1e-15);
    EXPECT_NEAR(probSumOfUniformsIn({1.0, 1.0}, -1.0, 1.5), 1.0 - 0.125, 1e-15);
    // Three: the Irwin–Hall CDF at 1.5 is 1/2 by symmetry; at 1, 1/6.
    EXPECT_NEAR(probSumOfUniformsIn({1.0, 1.0, 1.0}, -1.0, 1.5), 0.5, 1e-15);
    EXPECT_NEAR(probSumOfUniformsIn({1.0, 1.0, 1.0}, -1.0, 1.0), 1.0 / 6.0, 1e-15);
    // Widths scale: U[0,2) + U[0,3) below 2 = ∫ P(U2 <= 2 - x) = (2·2/2)/(2·3) = 1/3.
    EXPECT_NEAR(probSumOfUniformsIn({2.0, 3.0}, -1.0, 2.0), 1.0 / 3.0, 1e-15);
    EXPECT_EQ(probSumOfUniformsIn({}, -1.0, 1.0), 1.0);
    EXPECT_EQ(probSumOfUniformsIn({1.0}, 0.5, 0.5), 0.0);
}

TEST(Analytic, EveryCasesPixelMeansMatchMonteCarlo) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const std::string& name : caseNames()) {
        const AnalyticIntegrand c = makeCase(name, 32, 24);
        const std::vector<double> exact = c.exactImage();
        const int D = c.space().D();
        // The pixel with the largest difference to its right neighbour (an edge),
        // and a fixed interior one.
        int edge = 0;
        double best = -1.0;
        for (int p = 0; p + 1 < 32 * 24; ++p) {
            if (p % 32 == 31) continue;
            const double d = std::abs(exact[p * 3] - exact[(p + 1) * 3]);
            if (d > best) best = d, edge = p;
        }
        for (int p : {edge, 12 * 32 + 9}) {
            const int px = p % 32, py = p / 32;
            const int n = 1 << 20;
            double sum = 0.0, sum2 = 0.0;
            std::vector<double> q(D);
            for (int i = 0; i < n; ++i) {
                q[0] = (px + u(rng)) / 32.0;
                q[1] = (py + u(rng)) / 24.0;
                for (int d = 2; d < D; ++d) q[d] = u(rng);
                const double v = c.value(q.data())[0];
                sum += v;
                sum2 += v * v;
            }
            const double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
            EXPECT_NEAR(exact[p * 3], mean, 5.0 * se + 1e-9 * std::abs(mean)) << name << " pixel " << px << "," << py;
        }
    }
}
