// analytic.h — integrands whose pixel means are known in closed form.
//
// A sampler is judged by its error against an exact truth (DESIGN.md; issue
// "The kd-tree sampler gives the right image"). These integrands are sums of
// terms, each a colour times a product of factors over disjoint sets of
// dimensions, so that the mean of a term over a pixel's slab (x, y in the
// pixel, every other dimension over [0,1)) is the product of the factors'
// means, each in closed form:
//   Band     1 when lo < Σ_d c_d·q_d <= hi: the probability that a sum of
//            independent uniforms lies in an interval (the CDF of a sum of
//            uniforms, by inclusion–exclusion in long double);
//   Ramp     a + b·q_d (its mean is its value at the slab's centre);
//   ExpRamp  10^(a + b·q_d) (its antiderivative).
// Coordinates q: x and y in pixels (q_x = x·W), the other dimensions in [0,1).
// The library uses them in tests and in bench/ (kdar_analytic_bench).
#pragma once

#include <array>
#include <string>
#include <variant>
#include <vector>

#include "kdar/integrand.h"

namespace kdar::analytic {

// Coefficients are indexed by Dim (x, y, t, u, v, ls, lt), not by position in
// the render space, so a case reads the same whatever else the space holds.
using DimCoeffs = std::array<double, 7>;

struct Band {
    DimCoeffs c{};
    double lo = 0.0, hi = 0.0;  // lo < Σ c_d q_d <= hi; hi may be +inf, lo -inf
};
struct Ramp {
    Dim dim = Dim::X;
    double a = 0.0, b = 0.0;  // a + b·q
};
struct ExpRamp {
    Dim dim = Dim::X;
    double a = 0.0, b = 0.0;  // 10^(a + b·q)
};
using Factor = std::variant<Band, Ramp, ExpRamp>;

struct Term {
    std::array<double, 3> rgb{1.0, 1.0, 1.0};
    std::vector<Factor> factors;  // over disjoint dimension sets (checked)
};

// P(lo < Σ w_i·U_i <= hi) for independent U_i ~ U[0,1], w_i > 0.
double probSumOfUniformsIn(const std::vector<double>& widths, double lo, double hi);

class AnalyticIntegrand final : public Integrand {
public:
    // Throws kdar::Error when a factor uses a dimension the space lacks or two
    // factors of a term share a dimension.
    AnalyticIntegrand(std::string name, std::string description, RenderSpace space, int width, int height,
                      std::vector<Term> terms);

    const RenderSpace& space() const override { return space_; }
    void evaluate(const float* points, std::size_t count, SampleValue* out) const override;

    const std::string& name() const { return name_; }
    const std::string& description() const { return description_; }
    int width() const { return width_; }
    int height() const { return height_; }
    // Exact pixel means, W·H·3 (row-major, top row first, as Image).
    std::vector<double> exactImage() const;
    // The value at one point (D coordinates in render-space order), in double.
    std::array<double, 3> value(const double* point) const;

private:
    std::string name_, description_;
    RenderSpace space_;
    int width_, height_;
    std::vector<Term> terms_;
};

// The catalogue: moving-edge (x y t), defocus-rects (x y u v), penumbra
// (x y ls lt), edge-7d, thin-lines, strobe (x y t), zero-beside-lit (x y t u v),
// black-beside-ramp, hdr-ramp, small-light (x y). Positions scale with W, H.
std::vector<std::string> caseNames();
AnalyticIntegrand makeCase(const std::string& name, int width, int height);

}  // namespace kdar::analytic
