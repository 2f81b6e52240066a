// pbrt_spectra.cpp — named-spectrum table and .spd parsing (see pbrt_spectra.h).
#include "scene/pbrt_spectra.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace kdar::pbrt {

namespace {

struct NamedRgb {
    const char* name;
    float r, g, b;
};

// Complex indices of refraction of pbrt-v4's built-in metals at about 630/532/465 nm
// (from the measured tables pbrt ships; rounded). Dielectric entries have k = 0.
constexpr NamedRgb kTable[] = {
    {"metal-Ag-eta", 0.155f, 0.117f, 0.138f},   {"metal-Ag-k", 4.828f, 3.122f, 2.147f},
    {"metal-Al-eta", 1.657f, 0.880f, 0.521f},   {"metal-Al-k", 9.224f, 6.270f, 4.837f},
    {"metal-Au-eta", 0.143f, 0.375f, 1.442f},   {"metal-Au-k", 3.983f, 2.386f, 1.603f},
    {"metal-Cu-eta", 0.200f, 0.924f, 1.102f},   {"metal-Cu-k", 3.913f, 2.453f, 2.142f},
    {"metal-CuZn-eta", 0.444f, 0.527f, 1.094f}, {"metal-CuZn-k", 3.695f, 2.765f, 1.829f},
    {"metal-MgO-eta", 1.732f, 1.738f, 1.745f},  {"metal-MgO-k", 0.0f, 0.0f, 0.0f},
    {"metal-TiO2-eta", 2.874f, 2.980f, 3.149f}, {"metal-TiO2-k", 0.0f, 0.0f, 0.0f},
    // Common glasses (pbrt-v4 names), as constant IORs.
    {"glass-BK7", 1.515f, 1.519f, 1.524f},      {"glass-BAF10", 1.667f, 1.673f, 1.680f},
    {"glass-F11", 1.617f, 1.625f, 1.636f},
};

}  // namespace

bool namedSpectrumRgb(const std::string& name, glm::vec3& out) {
    for (const NamedRgb& e : kTable)
        if (name == e.name) {
            out = glm::vec3(e.r, e.g, e.b);
            return true;
        }
    return false;
}

std::vector<double> parseSpectrumFile(const std::string& text, std::string& why) {
    std::vector<double> v;
    size_t i = 0;
    while (i < text.size()) {
        const char ch = text[i];
        if (ch == '#') {
            while (i < text.size() && text[i] != '\n') ++i;
        } else if (std::isspace(static_cast<unsigned char>(ch))) {
            ++i;
        } else {
            size_t end = i;
            while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end])) && text[end] != '#') ++end;
            const std::string word = text.substr(i, end - i);
            char* stop = nullptr;
            const double x = std::strtod(word.c_str(), &stop);
            if (stop != word.c_str() + word.size() || !std::isfinite(x)) {
                why = "\"" + word + "\" is not a number";
                return {};
            }
            v.push_back(x);
            i = end;
        }
    }
    if (v.empty() || v.size() % 2 != 0) {
        why = v.empty() ? "no wavelength/value pairs" : "an odd count of numbers (" + std::to_string(v.size()) + ")";
        return {};
    }
    for (size_t k = 2; k < v.size(); k += 2)
        if (!(v[k] > v[k - 2])) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "wavelengths must increase (%g then %g)", v[k - 2], v[k]);
            why = buf;
            return {};
        }
    return v;
}

glm::vec3 fresnelNormalIncidence(const glm::vec3& eta, const glm::vec3& k) {
    glm::vec3 out;
    for (int c = 0; c < 3; ++c) {
        float num = (eta[c] - 1.0f) * (eta[c] - 1.0f) + k[c] * k[c];
        float den = (eta[c] + 1.0f) * (eta[c] + 1.0f) + k[c] * k[c];
        out[c] = den > 0.0f ? num / den : 0.0f;
    }
    return out;
}

}  // namespace kdar::pbrt
