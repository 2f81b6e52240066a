// budget.cpp — see budget.h.
#include "sampler/budget.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace kdar::sampler {

InitialSizing initialSizing(uint64_t NT, int D, double omega, std::size_t memBytes, int u0,
                            std::size_t bytesPerSample) {
    InitialSizing s;
    s.NT = NT;
    s.Mc = std::max(1.0, double(memBytes) / double(std::max<std::size_t>(bytesPerSample, 1)));
    s.NDelta = uint64_t(std::floor(omega * double(NT) * D / s.Mc + 1.0));
    // ω also places NI in the 1–5 % band (docs/sampler.md, "Stage 1"): at the
    // default --mem, Eq. 1's NΔ·UΩ alone is far below 1 % and ω would change nothing.
    double ni = std::max(double(s.NDelta) * u0, (0.01 + 0.04 * omega) * double(NT));
    double lo = std::ceil(0.01 * double(NT)), hi = std::floor(0.05 * double(NT));
    ni = std::min(std::max(ni, lo), std::max(hi, lo));
    // Stage 1 holds all NI samples in one tree: at most what the memory budget
    // holds (Mc) and what 32-bit sample indices address. Only huge NT reach
    // this cap (spp 10^6 at 64x64 would otherwise ask for 4.7 GB); NI then falls
    // below 1 % of NT and stage 2 gets the rest.
    ni = std::min(ni, std::min(std::floor(s.Mc), double(kMaxStage1Samples)));
    s.NI = std::min<uint64_t>(NT, std::max<uint64_t>(1, uint64_t(ni)));
    return s;
}

std::vector<uint64_t> largestRemainder(const std::vector<double>& weights, uint64_t total) {
    const size_t m = weights.size();
    std::vector<uint64_t> B(m, 0);
    double sw = 0.0;
    for (double w : weights) sw += std::max(0.0, w);
    if (m == 0 || total == 0) return B;
    std::vector<double> frac(m);
    uint64_t given = 0;
    for (size_t i = 0; i < m; ++i) {
        const double q = sw > 0.0 ? std::max(0.0, weights[i]) / sw * double(total) : double(total) / double(m);
        const double f = std::floor(q);
        B[i] = std::min<uint64_t>(uint64_t(f), total);
        frac[i] = q - f;
        given += B[i];
    }
    std::vector<size_t> order(m);
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return frac[a] > frac[b] || (frac[a] == frac[b] && a < b); });
    for (size_t k = 0; given < total; ++k, ++given) B[order[k % m]]++;
    for (size_t k = m; given > total; --k) {  // floors can overshoot only by rounding of q
        const size_t i = order[(k - 1) % m];
        if (B[i] > 0) { B[i]--; given--; }
        if (k == 1) k = m + 1;
    }
    return B;
}

std::vector<uint64_t> applyMinimum(const std::vector<uint64_t>& B, const std::vector<uint64_t>& minimum) {
    const uint64_t T = std::accumulate(B.begin(), B.end(), uint64_t(0));
    const uint64_t M = std::accumulate(minimum.begin(), minimum.end(), uint64_t(0));
    std::vector<double> w(B.size());
    if (M >= T) {
        for (size_t i = 0; i < B.size(); ++i) w[i] = double(minimum[i]);
        return largestRemainder(w, T);
    }
    double sw = 0.0;
    for (size_t i = 0; i < B.size(); ++i) sw += w[i] = B[i] > minimum[i] ? double(B[i] - minimum[i]) : 0.0;
    if (!(sw > 0.0))
        for (size_t i = 0; i < B.size(); ++i) w[i] = double(B[i]);
    std::vector<uint64_t> r = largestRemainder(w, T - M);
    for (size_t i = 0; i < B.size(); ++i) r[i] += minimum[i];
    return r;
}

std::vector<uint64_t> computeBudgets(const std::vector<double>& err, const std::vector<double>& vol,
                                     const std::vector<uint64_t>& n, uint64_t NT) {
    const size_t m = err.size();
    std::vector<uint64_t> B(m, 0);
    if (m == 0) return B;
    uint64_t have = std::accumulate(n.begin(), n.end(), uint64_t(0));
    if (have >= NT) return B;
    const uint64_t target = NT - have;
    double se = 0.0, sv = 0.0;
    for (size_t i = 0; i < m; ++i) {
        if (std::isfinite(err[i]) && err[i] > 0.0) se += err[i];
        sv += vol[i];
    }
    const bool byVolume = !(se > 0.0) || !std::isfinite(se);
    std::vector<double> raw(m, 0.0);
    double sr = 0.0;
    for (size_t i = 0; i < m; ++i) {
        double w = byVolume ? (sv > 0.0 ? vol[i] / sv : 1.0 / double(m))
                            : ((std::isfinite(err[i]) && err[i] > 0.0) ? err[i] / se : 0.0);
        raw[i] = std::max(0.0, w * double(NT) - double(n[i]));
        sr += raw[i];
    }
    if (!(sr > 0.0)) {  // every subspace already holds its share: spread evenly
        for (size_t i = 0; i < m; ++i) raw[i] = 1.0;
        sr = double(m);
    }
    std::vector<double> frac(m);
    uint64_t given = 0;
    for (size_t i = 0; i < m; ++i) {
        double q = raw[i] / sr * double(target);
        double f = std::floor(q);
        B[i] = uint64_t(f);
        frac[i] = q - f;
        given += B[i];
    }
    // Floors can overshoot only by rounding of q; take back from the smallest remainders.
    std::vector<size_t> order(m);
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return frac[a] > frac[b] || (frac[a] == frac[b] && a < b);
    });
    size_t k = 0;
    while (given < target) {
        B[order[k % m]]++;
        given++;
        k++;
    }
    for (size_t r = m; given > target && r > 0; --r) {
        size_t i = order[(r - 1) % m];
        if (B[i] > 0) { B[i]--; given--; if (r == 1 && given > target) r = m + 1; }
    }
    return B;
}

}  // namespace kdar::sampler
