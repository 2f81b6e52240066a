// tracer_fresnel_test.cpp — the conductor Fresnel term trFrComplex (shaders/tracer/tmath.h)
// against an independent double-precision evaluation with std::complex of pbrt-v4's
// FrComplex, and its closed-form limits: normal incidence ((η−1)² + k²)/((η+1)² + k²),
// grazing incidence 1, and for k = 0 the dielectric Fresnel equations.
#include "tracer/shader_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace {

double frComplex(double cosI, std::complex<double> eta) {
    const double sin2I = 1.0 - cosI * cosI;
    const std::complex<double> sin2T = sin2I / (eta * eta);
    const std::complex<double> cosT = std::sqrt(1.0 - sin2T);
    const std::complex<double> parl = (eta * cosI - cosT) / (eta * cosI + cosT);
    const std::complex<double> perp = (cosI - eta * cosT) / (cosI + eta * cosT);
    return (std::norm(parl) + std::norm(perp)) / 2.0;
}

double dielectric(double cosI, double eta) {  // Fresnel equations, light from outside into index eta
    const double sinT = std::sqrt(1.0 - cosI * cosI) / eta, cosT = std::sqrt(1.0 - sinT * sinT);
    const double rs = (cosI - eta * cosT) / (cosI + eta * cosT), rp = (eta * cosI - cosT) / (eta * cosI + cosT);
    return (rs * rs + rp * rp) / 2.0;
}

}  // namespace

TEST(TracerFresnel, ConductorTermMatchesComplexArithmeticAndItsLimits) {
    const double etas[] = {0.2, 0.47, 1.0, 1.5, 2.9}, ks[] = {0.0, 0.5, 2.4, 3.9, 200.0};
    for (double eta : etas)
        for (double k : ks) {
            for (int i = eta == 1.0 && k == 0.0 ? 1 : 0; i <= 64; ++i) {  // index-matched at grazing: 0/0
                const double c = i / 64.0;
                const double want = frComplex(c, {eta, k});
                const float got = kdar::shader::trFrComplex(float(c), float(eta), float(k));
                ASSERT_NEAR(got, want, 2e-5 + 1e-5 * want) << "eta " << eta << " k " << k << " cos " << c;
                ASSERT_GE(got, 0.0f);
                ASSERT_LE(got, 1.0f + 1e-6f);
            }
            const double f0 = ((eta - 1) * (eta - 1) + k * k) / ((eta + 1) * (eta + 1) + k * k);
            EXPECT_NEAR(kdar::shader::trFrComplex(1.0f, float(eta), float(k)), f0, 1e-6 + 1e-6 * f0);
            EXPECT_NEAR(kdar::shader::trFrComplex(0.0f, float(eta), float(k)), 1.0, 1e-5) << "grazing";
        }
    for (double eta : {1.33, 1.5, 2.4})
        for (int i = 1; i <= 16; ++i)
            EXPECT_NEAR(kdar::shader::trFrComplex(i / 16.0f, float(eta), 0.0f), dielectric(i / 16.0, eta), 1e-5);
}
