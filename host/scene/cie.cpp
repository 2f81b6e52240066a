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

// XYZ → linear sRGB (IEC 61966-2-1: Rec. 709 primaries, D65 white).
glm::vec3 toSrgb(const glm::dvec3& c) {
    return glm::vec3(float(3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z),
                     float(-0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z),
                     float(0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z));
}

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

}  // namespace kdar::pbrt
