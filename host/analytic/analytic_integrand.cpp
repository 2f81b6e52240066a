// analytic_integrand.cpp — evaluation and exact pixel means of the closed-form
// integrands of kdar/analytic.h.
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "kdar/analytic.h"
#include "kdar/error.h"

namespace kdar::analytic {

namespace {

constexpr int kDims = 7;

// Dimensions a factor reads, as a bit set over Dim.
unsigned dimsOf(const Factor& f) {
    if (const Band* b = std::get_if<Band>(&f)) {
        unsigned m = 0;
        for (int d = 0; d < kDims; ++d)
            if (b->c[d] != 0.0) m |= 1u << d;
        return m;
    }
    if (const Ramp* r = std::get_if<Ramp>(&f)) return 1u << int(r->dim);
    return 1u << int(std::get<ExpRamp>(f).dim);
}

// The slab of pixel (px, py): q_d = base_d + U_d, U_d ~ U[0,1) (base 0 for d >= 2).
struct Slab {
    double base[kDims] = {};
};

double bandMean(const Band& b, const Slab& s) {
    double shift = 0.0;
    std::vector<double> widths;
    for (int d = 0; d < kDims; ++d) {
        const double c = b.c[d];
        if (c == 0.0) continue;
        shift += c * s.base[d];
        if (c < 0.0) shift += c;  // c·U = c + |c|·(1 − U), 1 − U uniform too
        widths.push_back(std::abs(c));
    }
    return probSumOfUniformsIn(widths, b.lo - shift, b.hi - shift);
}

double factorMean(const Factor& f, const Slab& s) {
    if (const Band* b = std::get_if<Band>(&f)) return bandMean(*b, s);
    if (const Ramp* r = std::get_if<Ramp>(&f)) return r->a + r->b * (s.base[int(r->dim)] + 0.5);
    const ExpRamp& e = std::get<ExpRamp>(f);
    const double q0 = s.base[int(e.dim)];
    if (e.b == 0.0) return std::pow(10.0, e.a);
    // ∫_{q0}^{q0+1} 10^(a+bq) dq = (10^(a+b(q0+1)) − 10^(a+b·q0)) / (b ln 10)
    return (std::pow(10.0, e.a + e.b * (q0 + 1.0)) - std::pow(10.0, e.a + e.b * q0)) / (e.b * std::log(10.0));
}

double factorValue(const Factor& f, const double* q) {
    if (const Band* b = std::get_if<Band>(&f)) {
        double s = 0.0;
        for (int d = 0; d < kDims; ++d)
            if (b->c[d] != 0.0) s += b->c[d] * q[d];
        return (b->lo < s && s <= b->hi) ? 1.0 : 0.0;
    }
    if (const Ramp* r = std::get_if<Ramp>(&f)) return r->a + r->b * q[int(r->dim)];
    const ExpRamp& e = std::get<ExpRamp>(f);
    return std::pow(10.0, e.a + e.b * q[int(e.dim)]);
}

}  // namespace

double probSumOfUniformsIn(const std::vector<double>& widths, double lo, double hi) {
    if (!(lo < hi)) return 0.0;
    const int n = int(widths.size());
    if (n == 0) return (lo < 0.0 && 0.0 <= hi) ? 1.0 : 0.0;
    long double total = 0.0L, prod = 1.0L, fact = 1.0L;
    for (int i = 0; i < n; ++i) {
        total += widths[i];
        prod *= widths[i];
        fact *= (i + 1);
    }
    // F(z) = P(S <= z) = Σ_{A ⊆ widths} (−1)^|A| (z − Σ_A w)_+^n / (n! Π w).
    auto cdf = [&](double zd) -> long double {
        const long double z = zd;
        if (!(z > 0.0L)) return 0.0L;
        if (z >= total) return 1.0L;
        long double acc = 0.0L;
        for (unsigned m = 0; m < (1u << n); ++m) {
            long double shifted = z;
            int bits = 0;
            for (int i = 0; i < n; ++i)
                if (m & (1u << i)) {
                    shifted -= widths[i];
                    bits++;
                }
            if (shifted <= 0.0L) continue;
            long double p = 1.0L;
            for (int i = 0; i < n; ++i) p *= shifted;
            acc += (bits & 1) ? -p : p;
        }
        return std::clamp(acc / (fact * prod), 0.0L, 1.0L);
    };
    const long double hiP = std::isinf(hi) ? 1.0L : cdf(hi);
    const long double loP = std::isinf(lo) ? 0.0L : cdf(lo);
    return double(std::max(0.0L, hiP - loP));
}

AnalyticIntegrand::AnalyticIntegrand(std::string name, std::string description, RenderSpace space, int width,
                                     int height, std::vector<Term> terms)
    : name_(std::move(name)), description_(std::move(description)), space_(std::move(space)), width_(width),
      height_(height), terms_(std::move(terms)) {
    if (width_ <= 0 || height_ <= 0) throw Error(fmt::format("analytic case {}: resolution must be positive", name_));
    unsigned present = 0;
    for (Dim d : space_.dims) present |= 1u << int(d);
    for (size_t t = 0; t < terms_.size(); ++t) {
        unsigned used = 0;
        for (const Factor& f : terms_[t].factors) {
            const unsigned m = dimsOf(f);
            if (m & ~present)
                throw Error(fmt::format("analytic case {}: term {} uses a dimension the render space lacks", name_, t));
            if (m & used)
                throw Error(fmt::format("analytic case {}: term {} has two factors over one dimension", name_, t));
            used |= m;
        }
    }
}

std::array<double, 3> AnalyticIntegrand::value(const double* point) const {
    double q[kDims] = {};
    for (int i = 0; i < space_.D(); ++i) q[int(space_.dims[i])] = point[i];
    q[int(Dim::X)] *= width_;
    q[int(Dim::Y)] *= height_;
    std::array<double, 3> v{0.0, 0.0, 0.0};
    for (const Term& t : terms_) {
        double f = 1.0;
        for (const Factor& fac : t.factors) {
            f *= factorValue(fac, q);
            if (f == 0.0) break;
        }
        for (int c = 0; c < 3; ++c) v[c] += t.rgb[c] * f;
    }
    return v;
}

void AnalyticIntegrand::evaluate(const float* points, std::size_t count, SampleValue* out) const {
    const int D = space_.D();
    double p[kDims];
    for (std::size_t i = 0; i < count; ++i) {
        for (int d = 0; d < D; ++d) p[d] = points[i * D + d];
        const std::array<double, 3> v = value(p);
        SampleValue& o = out[i];
        for (int c = 0; c < 3; ++c) o.rgb[c] = float(v[c]);
        o.depth = 1.0f;
        o.velocity[0] = o.velocity[1] = 0.0f;
    }
}

std::vector<double> AnalyticIntegrand::exactImage() const {
    std::vector<double> img(size_t(width_) * height_ * 3, 0.0);
    for (int py = 0; py < height_; ++py)
        for (int px = 0; px < width_; ++px) {
            Slab s;
            s.base[int(Dim::X)] = px;
            s.base[int(Dim::Y)] = py;
            double* o = &img[(size_t(py) * width_ + px) * 3];
            for (const Term& t : terms_) {
                double m = 1.0;
                for (const Factor& f : t.factors) m *= factorMean(f, s);
                for (int c = 0; c < 3; ++c) o[c] += t.rgb[c] * m;
            }
        }
    return img;
}

}  // namespace kdar::analytic
