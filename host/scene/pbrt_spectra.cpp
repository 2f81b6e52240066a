// pbrt_spectra.cpp — .spd parsing and the Fresnel term at normal incidence (see pbrt_spectra.h).
#include "scene/pbrt_spectra.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace kdar::pbrt {

std::vector<double> parseFloatFile(const std::string& text, std::string& why) {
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
    return v;
}

std::vector<double> parseSpectrumFile(const std::string& text, std::string& why) {
    std::vector<double> v = parseFloatFile(text, why);
    if (!why.empty()) return {};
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
