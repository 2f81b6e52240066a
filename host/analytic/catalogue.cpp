// catalogue.cpp — the named closed-form cases of kdar/analytic.h. Each recreates
// one way an adaptive sampler goes wrong (issue "The kd-tree sampler gives the
// right image"): edges that move or blur in 3–7 dimensions, features narrower
// than the sample spacing, exactly-zero regions beside lit ones, and radiance
// over 60 decades. Positions are fractions of W and H plus fixed pixel offsets
// chosen so that no edge lies on a pixel boundary.
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "kdar/analytic.h"
#include "kdar/error.h"

namespace kdar::analytic {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

DimCoeffs coeffs(std::initializer_list<std::pair<Dim, double>> c) {
    DimCoeffs r{};
    for (auto [d, v] : c) r[int(d)] = v;
    return r;
}
Band band(std::initializer_list<std::pair<Dim, double>> c, double lo, double hi) { return Band{coeffs(c), lo, hi}; }
// lo < q_d <= hi along one dimension.
Band range(Dim d, double lo, double hi) { return band({{d, 1.0}}, lo, hi); }
Term constant(double v) { return Term{{v, v, v}, {}}; }
Term grey(double v, std::vector<Factor> f) { return Term{{v, v, v}, std::move(f)}; }

}  // namespace

std::vector<std::string> caseNames() {
    return {"moving-edge", "defocus-rects",     "penumbra", "edge-7d",  "thin-lines",
            "strobe",      "zero-beside-lit", "black-beside-ramp", "hdr-ramp", "small-light"};
}

AnalyticIntegrand makeCase(const std::string& name, int W, int H) {
    const double w = W, h = H;
    using D = Dim;
    if (name == "moving-edge") {
        // A bar 0.25 W wide, slanted (x + 0.25 y), moving 6 px left to right during the shutter.
        const double e = 0.55 * w + 0.3;
        return AnalyticIntegrand(name, "a slanted bar moving 6 px during the shutter (x y t)",
                                 makeRenderSpace(true, false, false), W, H,
                                 {constant(0.05),
                                  Term{{0.95, 0.6, 0.3}, {band({{D::X, 1.0}, {D::Y, 0.25}, {D::Time, -6.0}},
                                                               e - 0.25 * w, e)}}});
    }
    if (name == "defocus-rects") {
        // Thin lens with a square aperture: an image point moves by c·(2u−1, 2v−1).
        // Rectangle 1 is out of focus (c = 3 px), rectangle 2 nearly in focus (0.3 px); they add.
        auto rect = [&](std::array<double, 3> rgb, double x0, double x1, double y0, double y1, double c) {
            return Term{rgb, {band({{D::X, 1.0}, {D::LensU, 2.0 * c}}, x0 + c, x1 + c),
                              band({{D::Y, 1.0}, {D::LensV, 2.0 * c}}, y0 + c, y1 + c)}};
        };
        return AnalyticIntegrand(name, "two rectangles, one defocused by 3 px, one nearly in focus (x y u v)",
                                 makeRenderSpace(false, true, false), W, H,
                                 {constant(0.02), rect({1.0, 0.8, 0.6}, 0.15 * w + 0.3, 0.55 * w + 0.7,
                                                       0.2 * h + 0.4, 0.6 * h + 0.1, 3.0),
                                  rect({0.3, 0.5, 1.0}, 0.5 * w + 0.2, 0.85 * w + 0.6, 0.45 * h + 0.3,
                                       0.8 * h + 0.8, 0.3)});
    }
    if (name == "penumbra") {
        // The soft shadow of an occluder's corner under a square area light: the shadow
        // edges move 5 px (x) and 4 px (y) across the light.
        return AnalyticIntegrand(name, "the penumbra of an occluder corner, 5 px and 4 px wide (x y ls lt)",
                                 makeRenderSpace(false, false, true), W, H,
                                 {constant(0.01),
                                  grey(0.99, {band({{D::X, 1.0}, {D::LightS, 5.0}}, -kInf, 0.5 * w + 2.8),
                                              band({{D::Y, 1.0}, {D::LightT, -4.0}}, 0.3 * h - 1.7, kInf)})});
    }
    if (name == "edge-7d") {
        // One slanted edge displaced by every non-image dimension: blurred over ~7 px.
        return AnalyticIntegrand(
            name, "a slanted edge blurred by t, u, v, ls, lt together (all 7 dims)",
            makeRenderSpace(true, true, true), W, H,
            {constant(0.1), grey(0.9, {band({{D::X, 1.0},
                                             {D::Y, 0.5},
                                             {D::Time, 2.0},
                                             {D::LensU, 1.5},
                                             {D::LensV, -1.5},
                                             {D::LightS, 1.0},
                                             {D::LightT, -1.0}},
                                            -kInf, 0.5 * w + 0.25 * h + 1.3)})});
    }
    if (name == "thin-lines") {
        // Vertical lines 1/64 px wide every 8 px, and one slanted line: far narrower than
        // the sample spacing; the background is exactly 0.
        std::vector<Term> t;
        for (double x = 3.3; x + 1.0 < w; x += 8.0) t.push_back(grey(1.0, {range(D::X, x, x + 1.0 / 64.0)}));
        t.push_back(Term{{1.0, 0.5, 0.25}, {band({{D::X, 1.0}, {D::Y, -0.5}}, 0.35 * w + 0.1, 0.35 * w + 0.1 + 1.0 / 64.0)}});
        return AnalyticIntegrand(name, "lines 1/64 px wide on an exactly-zero background (x y)",
                                 makeRenderSpace(false, false, false), W, H, std::move(t));
    }
    if (name == "strobe") {
        // A square lit for 1/1000 of the shutter at 1000× the background's level.
        return AnalyticIntegrand(name, "a square lit for 1/1000 of the shutter (x y t)",
                                 makeRenderSpace(true, false, false), W, H,
                                 {constant(0.1), grey(1000.0, {range(D::Time, 0.5, 0.501),
                                                               range(D::X, 0.25 * w + 0.4, 0.75 * w + 0.1),
                                                               range(D::Y, 0.25 * h + 0.2, 0.75 * h + 0.6)})});
    }
    if (name == "zero-beside-lit") {
        // A block moving 4 px and defocused (±1.5 px in x, ±1 px in y); everything
        // else is exactly 0.
        return AnalyticIntegrand(
            name, "a moving, defocused block on an exactly-zero background (x y t u v)",
            makeRenderSpace(true, true, false), W, H,
            {Term{{1.0, 0.9, 0.8},
                  {band({{D::X, 1.0}, {D::Time, -4.0}, {D::LensU, 3.0}}, 0.3 * w + 0.2, 0.6 * w + 0.7),
                   band({{D::Y, 1.0}, {D::LensV, 2.0}}, 0.3 * h + 0.1, 0.7 * h + 0.4)}}});
    }
    if (name == "black-beside-ramp") {
        // Left: a vertical ramp 0.2..1; right: exactly 0 (the boundary 0.37 px into a pixel).
        return AnalyticIntegrand(name, "a lit ramp beside an exactly-zero half (x y)",
                                 makeRenderSpace(false, false, false), W, H,
                                 {grey(1.0, {Ramp{D::Y, 0.2, 0.8 / h}, range(D::X, -kInf, std::floor(0.5 * w) + 0.37)})});
    }
    if (name == "hdr-ramp") {
        // Top half: 10^(−30 + 60 x/W), 1e-30 .. 1e30 across the image. Bottom half:
        // stripes 3.5 px wide alternating 1e30 and 1e-30.
        std::vector<Term> t;
        const double mid = std::floor(0.5 * h) + 0.5;
        t.push_back(grey(1.0, {ExpRamp{D::X, -30.0, 60.0 / w}, range(D::Y, -kInf, mid)}));
        int k = 0;
        for (double x = -0.2; x < w; x += 3.5, ++k)
            t.push_back(grey(k % 2 == 0 ? 1.0e30 : 1.0e-30, {range(D::X, x, x + 3.5), range(D::Y, mid, kInf)}));
        return AnalyticIntegrand(name, "an exponential ramp 1e-30..1e30 and hard 1e30 / 1e-30 stripes (x y)",
                                 makeRenderSpace(false, false, false), W, H, std::move(t));
    }
    if (name == "small-light") {
        // A 1.5 × 1.5 px emitter of 1e4 on a dim 0.02 wall.
        return AnalyticIntegrand(name, "a 1.5 px light of 1e4 on a 0.02 wall (x y)",
                                 makeRenderSpace(false, false, false), W, H,
                                 {constant(0.02), grey(1.0e4, {range(D::X, 0.5 * w - 0.8, 0.5 * w + 0.7),
                                                               range(D::Y, 0.5 * h - 0.6, 0.5 * h + 0.9)})});
    }
    std::string known;
    for (const std::string& n : caseNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error(fmt::format("unknown analytic case '{}' (known: {})", name, known));
}

}  // namespace kdar::analytic
