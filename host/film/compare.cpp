// compare.cpp — compareImages, compareFiles, formatCompare, compareJson.
#include "film/compare.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "film/exr_io.h"
#include "film/image_check.h"
#include "kdar/error.h"

namespace kdar {
namespace {

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

// JSON has no infinity: write null for non-finite numbers.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

}  // namespace

CompareResult compareImages(const Image& test, const Image& reference) {
    checkImageConsistent(test, "compare: test image");
    checkImageConsistent(reference, "compare: reference image");
    if (test.width != reference.width || test.height != reference.height) {
        throw Error(fmt::format("compare: image sizes differ: test is {}x{}, reference is {}x{}",
                                test.width, test.height, reference.width, reference.height));
    }
    CompareResult r;
    r.width = test.width;
    r.height = test.height;

    double sumSq = 0.0, sumRel = 0.0;
    size_t finite = 0;
    const size_t n = test.pixelCount();
    for (size_t p = 0; p < n; ++p) {
        bool pixelDiffers = false;
        for (size_t c = 0; c < 3; ++c) {
            const float tf = test.rgb[3 * p + c], rf = reference.rgb[3 * p + c];
            if (!sameBits(tf, rf)) pixelDiffers = true;
            if (!std::isfinite(tf) || !std::isfinite(rf)) {
                ++r.nonFiniteValues;
                continue;
            }
            const double t = tf, ref = rf, d = t - ref;
            sumSq += d * d;
            sumRel += d * d / (ref * ref + 0.01);
            if (std::fabs(d) > r.maxAbsDiff) r.maxAbsDiff = std::fabs(d);
            ++finite;
        }
        if (pixelDiffers) ++r.differingPixels;
    }
    if (finite > 0) {
        r.mse = sumSq / double(finite);
        r.relMse = sumRel / double(finite);
        r.psnr = r.mse > 0.0 ? 10.0 * std::log10(1.0 / r.mse)
                             : std::numeric_limits<double>::infinity();
    } else {
        r.mse = r.relMse = std::numeric_limits<double>::infinity();
        r.psnr = -std::numeric_limits<double>::infinity();
    }

    r.sameChannels = test.aovs.size() == reference.aovs.size();
    bool aovsEqual = true;
    for (const auto& [name, values] : test.aovs) {
        auto it = reference.aovs.find(name);
        if (it == reference.aovs.end()) {
            r.sameChannels = false;
        } else if (!sameBits(values, it->second)) {
            aovsEqual = false;
        }
    }
    r.identical = r.differingPixels == 0 && r.sameChannels && aovsEqual;
    return r;
}

CompareResult compareFiles(const std::string& testPath, const std::string& referencePath) {
    Image test = readExr(testPath);
    Image reference = readExr(referencePath);
    if (test.width != reference.width || test.height != reference.height) {
        throw Error(fmt::format("compare: '{}' is {}x{} but '{}' is {}x{}", testPath, test.width,
                                test.height, referencePath, reference.width, reference.height));
    }
    return compareImages(test, reference);
}

std::string formatCompare(const CompareResult& r) {
    std::string s;
    s += fmt::format("size: {}x{}\n", r.width, r.height);
    s += fmt::format("MSE: {:.6e}\n", r.mse);
    s += fmt::format("relMSE: {:.6e}\n", r.relMse);
    if (std::isinf(r.psnr)) {
        s += fmt::format("PSNR: {}inf dB (peak 1)\n", r.psnr < 0 ? "-" : "");
    } else {
        s += fmt::format("PSNR: {:.3f} dB (peak 1)\n", r.psnr);
    }
    s += fmt::format("max abs diff: {:.6e}\n", r.maxAbsDiff);
    s += fmt::format("differing pixels: {} of {}\n", r.differingPixels,
                     size_t(r.width) * size_t(r.height));
    if (r.nonFiniteValues > 0) {
        s += fmt::format("non-finite values: {} (excluded from the metrics)\n", r.nonFiniteValues);
    }
    if (!r.sameChannels) s += "AOV channels: differ\n";
    s += fmt::format("bitwise identical: {}\n", r.identical ? "yes" : "no");
    return s;
}

std::string compareJson(const CompareResult& r) {
    nlohmann::json j = {
        {"width", r.width},
        {"height", r.height},
        {"mse", number(r.mse)},
        {"relMse", number(r.relMse)},
        {"psnr", number(r.psnr)},
        {"maxAbsDiff", number(r.maxAbsDiff)},
        {"differingPixels", r.differingPixels},
        {"nonFiniteValues", r.nonFiniteValues},
        {"sameChannels", r.sameChannels},
        {"identical", r.identical},
    };
    return j.dump();
}

}  // namespace kdar
