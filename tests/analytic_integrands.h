// analytic_integrands.h — C++ integrands with closed-form pixel integrals, for
// sampler tests that need an independent expectation.
#pragma once

#include <cmath>
#include <limits>

#include "kdar/integrand.h"

namespace kdar::test {

// f(s) = c everywhere: every pixel integral is exactly c.
class ConstantIntegrand : public Integrand {
public:
    ConstantIntegrand(RenderSpace space, float c) : space_(std::move(space)), c_(c) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float*, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) out[i] = SampleValue{{c_, c_, c_}, 1.0f, {0.0f, 0.0f}};
    }

private:
    RenderSpace space_;
    float c_;
};

// f(s) = x + 2y + Σ_{d≥2} s_d / (d+1) in red, constant 0.5 in green, 0 in blue.
// Pixel (px, py) of a W×H image integrates to
//   (px+0.5)/W + 2(py+0.5)/H + Σ_{d≥2} 0.5/(d+1).
class LinearIntegrand : public Integrand {
public:
    explicit LinearIntegrand(RenderSpace space) : space_(std::move(space)) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        const int D = space_.D();
        for (std::size_t i = 0; i < n; ++i) {
            const float* s = p + i * D;
            double v = s[0] + 2.0 * s[1];
            for (int d = 2; d < D; ++d) v += s[d] / (d + 1.0);
            out[i] = SampleValue{{float(v), 0.5f, 0.0f}, 1.0f, {0.0f, 0.0f}};
        }
    }
    double pixelIntegral(int px, int py, int W, int H) const {
        double v = (px + 0.5) / W + 2.0 * (py + 0.5) / H;
        for (int d = 2; d < space_.D(); ++d) v += 0.5 / (d + 1.0);
        return v;
    }

private:
    RenderSpace space_;
};

// Returns NaN for samples in the left-most pixel column.
class NanColumnIntegrand : public Integrand {
public:
    NanColumnIntegrand(RenderSpace space, int width) : space_(std::move(space)), width_(width) {}
    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        for (std::size_t i = 0; i < n; ++i) {
            float v = p[i * space_.D()] * width_ < 1.0f ? std::numeric_limits<float>::quiet_NaN() : 1.0f;
            out[i] = SampleValue{{v, v, v}, 1.0f, {0.0f, 0.0f}};
        }
    }

private:
    RenderSpace space_;
    int width_;
};

}  // namespace kdar::test
