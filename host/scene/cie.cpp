// cie.cpp — see cie.h.
#include "scene/cie.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include "kdar/error.h"

namespace kdar::pbrt {

namespace {

constexpr const char* kColordDir = "/usr/share/colord";

// One of colord's CGATS tables: SPECTRAL_START_NM, SPECTRAL_END_NM,
// SPECTRAL_BANDS, then NUMBER_OF_SETS rows of values between BEGIN_DATA and
// END_DATA.
struct Table {
    double start = 0.0, step = 0.0;
    std::vector<std::vector<double>> sets;
    double at(size_t set, double lambda) const {  // linear, zero outside
        const std::vector<double>& v = sets[set];
        const double x = (lambda - start) / step;
        if (!(x >= 0.0) || x > double(v.size() - 1)) return 0.0;
        const size_t i = std::min(size_t(x), v.size() - 2);
        const double t = x - double(i);
        return v[i] * (1.0 - t) + v[i + 1] * t;
    }
};

Table readTable(const std::string& path, size_t wantSets) {
    const std::string need = "; kdar reads the CIE tables of Debian's colord-data package (apt-get install colord-data)";
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot be read" + need);
    Table t;
    double end = 0.0;
    size_t bands = 0;
    std::string word;
    bool data = false;
    std::vector<double> row;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        if (!(ls >> word)) continue;
        if (!data) {
            if (word == "SPECTRAL_START_NM") ls >> t.start;
            else if (word == "SPECTRAL_END_NM") ls >> end;
            else if (word == "SPECTRAL_BANDS") ls >> bands;
            else if (word == "BEGIN_DATA") data = true;
            continue;
        }
        if (word == "END_DATA") break;
        row.clear();
        std::istringstream vs(line);
        double v;
        while (vs >> v) row.push_back(v);
        t.sets.push_back(row);
    }
    if (bands < 2 || !(end > t.start) || t.sets.size() < wantSets)
        throw Error(path + ": not a spectral table kdar understands" + need);
    for (const auto& s : t.sets)
        if (s.size() != bands) throw Error(path + ": a row has " + std::to_string(s.size()) + " of " +
                                           std::to_string(bands) + " bands" + need);
    t.step = (end - t.start) / double(bands - 1);
    return t;
}

const Table& observer() {
    static std::once_flag once;
    static Table table;
    std::call_once(once, [] { table = readTable(std::string(kColordDir) + "/cmf/CIE1931-2deg-XYZ.cmf", 3); });
    return table;
}

const Table& d65() {
    static std::once_flag once;
    static Table table;
    std::call_once(once, [] { table = readTable(std::string(kColordDir) + "/illuminant/CIE-D65.sp", 1); });
    return table;
}

// Σ s(λ)·(x̄, ȳ, z̄)(λ) every 1 nm over 360–830 nm, as pbrt sums its 1 nm
// tables (the 5 nm table interpolated linearly; the step cancels in every
// ratio kdar takes): a spectrum a few nm wide is seen.
glm::dvec3 xyzSum(const SpectrumFn& s) {
    const Table& cmf = observer();
    glm::dvec3 sum(0.0);
    for (int lambda = 360; lambda <= 830; ++lambda) {
        const double l = double(lambda), v = s(l);
        if (v != 0.0) sum += v * glm::dvec3(cmf.at(0, l), cmf.at(1, l), cmf.at(2, l));
    }
    return sum;
}

// XYZ → linear sRGB (IEC 61966-2-1: Rec. 709 primaries, D65 white); glm's
// matrices are column-major, so the rows of the standard appear as columns.
const glm::dmat3 kSrgbFromXyz(3.2404542, -0.9692660, 0.0556434,  // column X
                              -1.5371385, 1.8760108, -0.2040259,  // column Y
                              -0.4985314, 0.0415560, 1.0572252);  // column Z

glm::vec3 toSrgb(const glm::dvec3& c) { return glm::vec3(kSrgbFromXyz * c); }

}  // namespace

glm::vec3 illuminantRgb(const SpectrumFn& s) {
    const glm::dvec3 xyz = xyzSum(s);
    if (!(xyz.y > 0.0)) return glm::vec3(std::numeric_limits<float>::quiet_NaN());
    return toSrgb(xyz / xyz.y);
}

glm::vec3 reflectanceRgb(const SpectrumFn& s) {
    const Table& w = d65();
    const SpectrumFn white = [&w](double l) { return w.at(0, l); };
    const double norm = xyzSum(white).y;
    return toSrgb(xyzSum([&](double l) { return s(l) * w.at(0, l); }) / norm);
}

glm::vec3 spectrumRgb(const SpectrumFn& s, SpectrumRole role) {
    if (role == SpectrumRole::Illuminant) return illuminantRgb(s);
    if (role == SpectrumRole::Reflectance) return reflectanceRgb(s);
    return glm::vec3(float(s(630.0)), float(s(532.0)), float(s(465.0)));
}

glm::dvec2 chromaticity(const SpectrumFn& s) {
    const glm::dvec3 xyz = xyzSum(s);
    const double sum = xyz.x + xyz.y + xyz.z;
    return glm::dvec2(xyz.x / sum, xyz.y / sum);
}

namespace {
// pbrt-v4's named standard illuminants (spectrum.cpp): A, D50, D65, F1 … F12.
constexpr const char* kIlluminantNames[] = {"A",  "D50", "D65", "F1", "F2",  "F3",  "F4", "F5",
                                            "F6", "F7",  "F8",  "F9", "F10", "F11", "F12"};
}  // namespace

std::vector<std::string> standardIlluminantNames() {
    std::vector<std::string> names;
    for (const char* n : kIlluminantNames) names.push_back(std::string("stdillum-") + n);
    return names;
}

std::optional<SpectrumFn> standardIlluminant(const std::string& pbrtName) {
    const auto& kNames = kIlluminantNames;
    const std::string prefix = "stdillum-";
    if (pbrtName.rfind(prefix, 0) != 0) return std::nullopt;
    const std::string id = pbrtName.substr(prefix.size());
    bool known = false;
    for (const char* k : kNames) known = known || id == k;
    if (!known) return std::nullopt;
    const Table t = readTable(std::string(kColordDir) + "/illuminant/CIE-" + id + ".sp", 1);
    return SpectrumFn([t](double l) { return t.at(0, l); });
}

SpectrumFn piecewiseLinear(std::vector<double> pairs) {
    return [p = std::move(pairs)](double l) {
        const size_t n = p.size() / 2;
        if (n == 0 || l < p[0] || l > p[2 * (n - 1)]) return 0.0;
        for (size_t i = 0; i + 1 < n; ++i)
            if (l <= p[2 * (i + 1)]) {
                const double l0 = p[2 * i], l1 = p[2 * (i + 1)];
                const double t = l1 > l0 ? (l - l0) / (l1 - l0) : 0.0;
                return p[2 * i + 1] * (1.0 - t) + p[2 * (i + 1) + 1] * t;
            }
        return p[2 * (n - 1) + 1];
    };
}

SpectrumFn blackbody(double kelvin) {
    auto planck = [kelvin](double lambdaNm) {
        const double c = 299792458.0, h = 6.62606957e-34, kb = 1.3806488e-23;
        const double l = lambdaNm * 1e-9;
        return (2.0 * h * c * c) / (l * l * l * l * l * (std::exp((h * c) / (l * kb * kelvin)) - 1.0));
    };
    const double peak = planck(2.8977721e-3 / kelvin * 1e9);
    return [planck, peak](double l) { return planck(l) / peak; };
}

namespace {
// The CIE daylight components S0, S1, S2 every 10 nm over 300 … 830 nm.
constexpr int kDaylightBands = 54;
constexpr double kDaylightS[3][kDaylightBands] = {
    {0.04, 6, 29.6, 55.3, 57.3, 61.8, 61.5, 68.8, 63.4, 65.8, 94.8, 104.8,
     105.9, 96.8, 113.9, 125.6, 125.5, 121.3, 121.3, 113.5, 113.1, 110.8, 106.5, 108.8,
     105.3, 104.4, 100, 96, 95.1, 89.1, 90.5, 90.3, 88.4, 84, 85.1, 81.9,
     82.6, 84.9, 81.3, 71.9, 74.3, 76.4, 63.3, 71.7, 77, 65.2, 47.7, 68.6,
     65, 66, 61, 53.3, 58.9, 61.9},
    {0.02, 4.5, 22.4, 42, 40.6, 41.6, 38, 42.4, 38.5, 35, 43.4, 46.3,
     43.9, 37.1, 36.7, 35.9, 32.6, 27.9, 24.3, 20.1, 16.2, 13.2, 8.6, 6.1,
     4.2, 1.9, 0, -1.6, -3.5, -3.5, -5.8, -7.2, -8.6, -9.5, -10.9, -10.7,
     -12, -14, -13.6, -12, -13.3, -12.9, -10.6, -11.6, -12.2, -10.2, -7.8, -11.2,
     -10.4, -10.6, -9.7, -8.3, -9.3, -9.8},
    {0, 2, 4, 8.5, 7.8, 6.7, 5.3, 6.1, 3, 1.2, -1.1, -0.5,
     -0.7, -1.2, -2.6, -2.9, -2.8, -2.6, -2.6, -1.8, -1.5, -1.3, -1.2, -1,
     -0.5, -0.3, 0, 0.2, 0.5, 2.1, 3.2, 4.1, 4.7, 5.1, 6.7, 7.3,
     8.6, 9.8, 10.2, 8.3, 9.6, 8.5, 7, 7.6, 8, 6.7, 5.2, 7.4,
     6.8, 7, 6.4, 5.5, 6.1, 6.5}};

// Bradford's cone response (LMS from XYZ), the matrix pbrt-v4's WhiteBalance uses.
const glm::dmat3 kLmsFromXyz(0.8951, -0.7502, 0.0389,  // columns: X, Y, Z
                             0.2664, 1.7135, -0.0685,  //
                             -0.1614, 0.0367, 1.0296);

glm::dvec3 xyzOfChromaticity(const glm::dvec2& xy) {  // at luminance Y = 1
    return glm::dvec3(xy.x / xy.y, 1.0, (1.0 - xy.x - xy.y) / xy.y);
}
}  // namespace

SpectrumFn daylight(double kelvin) {
    const double cct = kelvin * 1.4388 / 1.4380;
    if (cct < 4000.0) return blackbody(cct);
    const double x = cct <= 7000.0
                         ? -4.607e9 / (cct * cct * cct) + 2.9678e6 / (cct * cct) + 0.09911e3 / cct + 0.244063
                         : -2.0064e9 / (cct * cct * cct) + 1.9018e6 / (cct * cct) + 0.24748e3 / cct + 0.23704;
    const double y = -3.0 * x * x + 2.870 * x - 0.275;
    const double M = 0.0241 + 0.2562 * x - 0.7341 * y;
    const double M1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / M;
    const double M2 = (0.0300 - 31.4424 * x + 30.0717 * y) / M;
    return [M1, M2](double l) {
        if (l < 300.0 || l > 830.0) return 0.0;
        const double t = (l - 300.0) / 10.0;
        const int i = std::min(int(t), kDaylightBands - 2);
        const double f = t - double(i);
        auto at = [&](int k) { return kDaylightS[0][k] + M1 * kDaylightS[1][k] + M2 * kDaylightS[2][k]; };
        return 0.01 * (at(i) * (1.0 - f) + at(i + 1) * f);
    };
}

glm::dmat3 whiteBalanceRgb(double kelvin) {
    const Table& w = d65();
    const glm::dvec3 src = kLmsFromXyz * xyzOfChromaticity(chromaticity(daylight(kelvin)));
    const glm::dvec3 dst = kLmsFromXyz * xyzOfChromaticity(chromaticity([&w](double l) { return w.at(0, l); }));
    const glm::dmat3 correct(dst.x / src.x, 0.0, 0.0, 0.0, dst.y / src.y, 0.0, 0.0, 0.0, dst.z / src.z);
    const glm::dmat3 balance = glm::inverse(kLmsFromXyz) * correct * kLmsFromXyz;
    return kSrgbFromXyz * balance * glm::inverse(kSrgbFromXyz);
}

}  // namespace kdar::pbrt
