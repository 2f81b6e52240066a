// convergence.cpp — see kdar/convergence.h.
#include "kdar/convergence.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>

#include <fmt/format.h>

namespace kdar::analytic {

namespace {

// Records, per pixel, the latest evaluation (in call order) of a sample of
// positive value, so that a pixel left exactly 0 where one landed is caught. The
// kd-tree sampler's first NI evaluations are stage 1, which steers and is not
// reconstructed (docs/sampler.md): `landed(p, NI)` counts only later ones.
class RecordingIntegrand final : public Integrand {
public:
    RecordingIntegrand(const AnalyticIntegrand& f)
        : f_(f), marks_(std::make_unique<std::atomic<uint64_t>[]>(size_t(f.width()) * f.height())) {
        clear();
    }
    const RenderSpace& space() const override { return f_.space(); }
    void evaluate(const float* p, std::size_t n, SampleValue* out) const override {
        f_.evaluate(p, n, out);
        const uint64_t first = seq_.fetch_add(n) + 1;  // 1-based: 0 means none
        const int D = f_.space().D(), W = f_.width(), H = f_.height();
        for (std::size_t i = 0; i < n; ++i) {
            if (!(out[i].rgb[0] > 0.0f || out[i].rgb[1] > 0.0f || out[i].rgb[2] > 0.0f)) continue;
            const int x = std::min(W - 1, int(p[i * D] * float(W)));
            const int y = std::min(H - 1, int(p[i * D + 1] * float(H)));
            std::atomic<uint64_t>& m = marks_[size_t(y) * W + x];
            uint64_t cur = m.load(std::memory_order_relaxed);
            while (cur < first + i && !m.compare_exchange_weak(cur, first + i, std::memory_order_relaxed)) {}
        }
    }
    // A positive sample after the first `skip` evaluations landed in the pixel.
    bool landed(size_t pixel, uint64_t skip) const { return marks_[pixel].load(std::memory_order_relaxed) > skip; }
    void clear() {
        for (size_t i = 0; i < size_t(f_.width()) * f_.height(); ++i) marks_[i].store(0);
        seq_.store(0);
    }

private:
    const AnalyticIntegrand& f_;
    std::unique_ptr<std::atomic<uint64_t>[]> marks_;
    mutable std::atomic<uint64_t> seq_{0};
};

double lum(const double* v) { return v[0] + v[1] + v[2]; }

}  // namespace

double Convergence::meanZ() const {
    if (meanImage == meanTruth) return 0.0;
    return meanSE > 0.0 ? (meanImage - meanTruth) / meanSE : INFINITY;
}
double Convergence::bandZ() const {
    if (bandImage == bandTruth) return 0.0;
    return bandSE > 0.0 ? (bandImage - bandTruth) / bandSE : INFINITY;
}
double Convergence::energyError() const { return meanTruth != 0.0 ? (meanImage - meanTruth) / meanTruth : 0.0; }

Convergence measure(const AnalyticIntegrand& c, const std::string& samplerName, const SamplerFn& sampler,
                    SamplerSettings base, int spp, int seeds) {
    const int W = c.width(), H = c.height();
    const size_t pixels = size_t(W) * H, values = pixels * 3;
    const std::vector<double> truth = c.exactImage();

    // Edge band: pixels whose truth differs from an 8-neighbour's by more than 1 %.
    std::vector<char> inBand(pixels, 0);
    int bandCount = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double t = lum(&truth[(size_t(y) * W + x) * 3]);
            for (int dy = -1; dy <= 1 && !inBand[size_t(y) * W + x]; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
                    const double u = lum(&truth[(size_t(ny) * W + nx) * 3]);
                    if (std::abs(u - t) > 0.01 * std::max(std::abs(u), std::abs(t))) {
                        inBand[size_t(y) * W + x] = 1;
                        break;
                    }
                }
            bandCount += inBand[size_t(y) * W + x];
        }

    Convergence r;
    r.caseName = c.name();
    r.sampler = samplerName;
    r.spp = spp;
    r.seeds = seeds;
    r.bandPixels = bandCount;
    for (size_t i = 0; i < values; ++i) r.meanTruth += truth[i];
    r.meanTruth /= double(values);
    for (size_t p = 0; p < pixels; ++p)
        if (inBand[p]) r.bandTruth += lum(&truth[p * 3]) / 3.0;
    if (bandCount > 0) r.bandTruth /= bandCount;

    std::vector<double> sum(values, 0.0), sumSq(values, 0.0);
    std::vector<double> means, bands;
    RecordingIntegrand rec(c);
    SamplerSettings s = base;
    s.width = W;
    s.height = H;
    s.spp = spp;
    for (int k = 0; k < seeds; ++k) {
        s.seed = base.seed + uint32_t(k);
        rec.clear();
        const auto t0 = std::chrono::steady_clock::now();
        const RenderResult res = sampler(rec, s);
        r.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::vector<float>& img = res.image.rgb;
        const uint64_t steering = uint64_t(res.stats.get("NI", 0.0));  // stage 1: not reconstructed
        double m = 0.0, b = 0.0, mse = 0.0, rel = 0.0;
        for (size_t i = 0; i < values; ++i) {
            const double v = img[i], d = v - truth[i];
            sum[i] += v;
            sumSq[i] += v * v;
            m += v;
            mse += d * d;
            rel += d * d / (truth[i] * truth[i] + 0.01);
        }
        for (size_t p = 0; p < pixels; ++p) {
            const bool truthZero = truth[p * 3] == 0.0 && truth[p * 3 + 1] == 0.0 && truth[p * 3 + 2] == 0.0;
            const bool imgZero = img[p * 3] == 0.0f && img[p * 3 + 1] == 0.0f && img[p * 3 + 2] == 0.0f;
            if (truthZero && !imgZero) r.zeroLeaks++;
            if (imgZero && rec.landed(p, steering)) r.lostPositives++;
            if (inBand[p]) b += (double(img[p * 3]) + img[p * 3 + 1] + img[p * 3 + 2]) / 3.0;
        }
        means.push_back(m / double(values));
        bands.push_back(bandCount > 0 ? b / bandCount : 0.0);
        r.mse += mse / double(values);
        r.relMSE += rel / double(values);
    }
    const double n = seeds;
    r.seconds /= n;
    r.mse /= n;
    r.relMSE /= n;
    auto meanAndSE = [&](const std::vector<double>& v, double& mean, double& se) {
        mean = 0.0;
        for (double x : v) mean += x;
        mean /= n;
        double ss = 0.0;
        for (double x : v) ss += (x - mean) * (x - mean);
        se = seeds > 1 ? std::sqrt(ss / (n - 1.0) / n) : 0.0;
    };
    meanAndSE(means, r.meanImage, r.meanSE);
    meanAndSE(bands, r.bandImage, r.bandSE);
    for (size_t i = 0; i < values; ++i) {
        const double m = sum[i] / n;
        const double var = seeds > 1 ? std::max(0.0, (sumSq[i] - n * m * m) / (n - 1.0)) : 0.0;
        const double w = 1.0 / (truth[i] * truth[i] + 0.01);
        const double d = m - truth[i];
        r.bias2 += (d * d - var / n) * w;
        r.variance += var * w;
        if (inBand[i / 3]) {
            const double se = std::sqrt(var / n);
            r.worstBandError = std::max(r.worstBandError, std::abs(d) / (se + 1e-3 * (std::abs(truth[i]) + 1e-30)));
        }
    }
    r.bias2 /= double(values);
    r.variance /= double(values);
    return r;
}

std::string formatRow(const Convergence* r) {
    if (!r)
        return fmt::format("{:<18} {:<8} {:>5} {:>10} {:>10} {:>8} {:>9} {:>7} {:>7} {:>6} {:>6} {:>8}", "case",
                           "sampler", "spp", "relMSE", "bias2", "bias2/%", "energy%", "meanZ", "bandZ", "leaks",
                           "lost", "s/render");
    const double frac = r->relMSE > 0.0 ? 100.0 * std::max(0.0, r->bias2) / r->relMSE : 0.0;
    return fmt::format("{:<18} {:<8} {:>5} {:>10.3e} {:>10.3e} {:>8.1f} {:>9.3f} {:>7.2f} {:>7.2f} {:>6} {:>6} {:>8.3f}",
                       r->caseName, r->sampler, r->spp, r->relMSE, r->bias2, frac, 100.0 * r->energyError(),
                       r->meanZ(), r->bandZ(), r->zeroLeaks, r->lostPositives, r->seconds);
}

}  // namespace kdar::analytic
