// conductor_fit.cpp — see conductor_fit.h.
#include "scene/conductor_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <map>
#include <mutex>
#include <tuple>
#include <vector>

namespace kdar::pbrt {

namespace {

constexpr int kAngles = 33;  // cos θ = 0, 1/32, …, 1

double cosAt(int j) { return double(j) / double(kAngles - 1); }

// Sum of squares of one channel's fitted curve against the film's, over the angles.
double channelError(const std::array<double, kAngles>& target, double eta, double k) {
    double e = 0.0;
    for (int j = 0; j < kAngles; ++j) {
        const double d = fresnelComplex(cosAt(j), eta, k) - target[size_t(j)];
        e += d * d;
    }
    return e;
}

// Nelder–Mead over (log eta, log k) from a start point: two parameters, a
// smooth error; 400 iterations bring it to the float precision of the index.
// The index is kept within eta ∈ [1e-3, 1e3], k ∈ [1e-6, 1e3]: every real
// metal's is inside, and a channel whose film curve is 1 (a colour at the
// edge of the gamut, clamped) is reached there (F0 = 1 − 4e-9).
glm::dvec2 bounded(const glm::dvec2& p) {
    return glm::dvec2(std::clamp(p.x, std::log(1e-3), std::log(1e3)), std::clamp(p.y, std::log(1e-6), std::log(1e3)));
}

glm::dvec2 minimise(const std::array<double, kAngles>& target, double eta0, double k0) {
    auto f = [&](const glm::dvec2& p) {
        const glm::dvec2 q = bounded(p);
        return channelError(target, std::exp(q.x), std::exp(q.y));
    };
    const double le = std::log(std::clamp(eta0, 1e-3, 1e3)), lk = std::log(std::clamp(k0, 1e-6, 1e3));
    std::array<glm::dvec2, 3> s = {glm::dvec2(le, lk), glm::dvec2(le + 0.1, lk), glm::dvec2(le, lk + 0.1)};
    std::array<double, 3> v = {f(s[0]), f(s[1]), f(s[2])};
    for (int it = 0; it < 400; ++it) {
        // Order best .. worst.
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2 - a; ++b)
                if (v[size_t(b)] > v[size_t(b) + 1]) {
                    std::swap(v[size_t(b)], v[size_t(b) + 1]);
                    std::swap(s[size_t(b)], s[size_t(b) + 1]);
                }
        const glm::dvec2 c = 0.5 * (s[0] + s[1]);
        const glm::dvec2 r = c + (c - s[2]);
        const double fr = f(r);
        if (fr < v[0]) {
            const glm::dvec2 e = c + 2.0 * (c - s[2]);
            const double fe = f(e);
            if (fe < fr) s[2] = e, v[2] = fe;
            else s[2] = r, v[2] = fr;
        } else if (fr < v[1]) {
            s[2] = r, v[2] = fr;
        } else {
            const glm::dvec2 k = c + 0.5 * (s[2] - c);
            const double fk = f(k);
            if (fk < v[2]) {
                s[2] = k, v[2] = fk;
            } else {  // shrink toward the best
                for (int i = 1; i < 3; ++i) {
                    s[size_t(i)] = s[0] + 0.5 * (s[size_t(i)] - s[0]);
                    v[size_t(i)] = f(s[size_t(i)]);
                }
            }
        }
    }
    size_t best = 0;
    for (size_t i = 1; i < 3; ++i)
        if (v[i] < v[best]) best = i;
    const glm::dvec2 q = bounded(s[best]);
    return glm::dvec2(std::exp(q.x), std::exp(q.y));
}

}  // namespace

double fresnelComplex(double cosI, double eta, double k) {
    using C = std::complex<double>;
    const double c = std::clamp(cosI, 0.0, 1.0);
    if (c == 0.0) return 1.0;  // grazing: the limit
    const C n(eta, k);
    const C sin2T = (1.0 - c * c) / (n * n);
    const C cosT = std::sqrt(1.0 - sin2T);
    const C rParl = (n * c - cosT) / (n * c + cosT);
    const C rPerp = (c - n * cosT) / (c + n * cosT);
    return 0.5 * (std::norm(rParl) + std::norm(rPerp));
}

glm::dvec3 filmFresnel(const SpectrumFn& eta, const SpectrumFn& k, double cosI) {
    return glm::dvec3(reflectanceRgb([&](double l) { return fresnelComplex(cosI, eta(l), k(l)); }));
}

SpectrumFn heldAtEnds(const std::vector<double>& pairs) {
    const SpectrumFn f = piecewiseLinear(pairs);
    const double lo = pairs.front(), hi = pairs[pairs.size() - 2];
    return [f, lo, hi](double l) { return f(std::clamp(l, lo, hi)); };
}

ConductorFit fitConductor(const SpectrumFn& eta, const SpectrumFn& k) {
    std::array<std::array<double, kAngles>, 3> target{};
    for (int j = 0; j < kAngles; ++j) {
        const glm::dvec3 t = filmFresnel(eta, k, cosAt(j));
        // Outside sRGB's gamut a channel can exceed 1 (gold's red: 1.02 at
        // normal incidence) or fall below 0; a Fresnel term cannot: clamped,
        // and the error below counts what the clamp loses.
        for (int c = 0; c < 3; ++c) target[size_t(c)][size_t(j)] = t[c];
    }
    std::array<std::array<double, kAngles>, 3> reachable = target;
    for (auto& channel : reachable)
        for (double& v : channel) v = std::clamp(v, 0.0, 1.0);
    const double wavelength[3] = {630.0, 532.0, 465.0};
    ConductorFit fit;
    for (int c = 0; c < 3; ++c) {
        const glm::dvec2 p = minimise(reachable[size_t(c)], eta(wavelength[c]), k(wavelength[c]));
        fit.eta[c] = float(p.x);
        fit.k[c] = float(p.y);
        for (int j = 0; j < kAngles; ++j)
            fit.maxError = std::max(fit.maxError, std::fabs(fresnelComplex(cosAt(j), double(fit.eta[c]), double(fit.k[c])) -
                                                            target[size_t(c)][size_t(j)]));
    }
    return fit;
}

ConductorFit fitConductorTables(const std::vector<double>& etaPairs, const std::vector<double>& kPairs,
                                double relativeTo) {
    using Key = std::tuple<std::vector<double>, std::vector<double>, double>;
    static std::mutex lock;
    static std::map<Key, ConductorFit> fits;
    Key key{etaPairs, kPairs, relativeTo};
    {
        std::lock_guard<std::mutex> guard(lock);
        if (auto it = fits.find(key); it != fits.end()) return it->second;
    }
    const SpectrumFn eta = heldAtEnds(etaPairs), k = heldAtEnds(kPairs);
    const ConductorFit fit = fitConductor([&](double l) { return eta(l) / relativeTo; },
                                          [&](double l) { return k(l) / relativeTo; });
    std::lock_guard<std::mutex> guard(lock);
    fits.emplace(std::move(key), fit);
    return fit;
}

}  // namespace kdar::pbrt
