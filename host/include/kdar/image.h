// image.h — a rendered image: RGB plus named AOV channels, row-major, top row first.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace kdar {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;                          // width*height*3
    std::map<std::string, std::vector<float>> aovs;  // name → width*height values

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, 0.0f) {}
    size_t pixelCount() const { return size_t(width) * size_t(height); }
    std::vector<float>& aov(const std::string& name) {
        auto& v = aovs[name];
        v.resize(pixelCount(), 0.0f);
        return v;
    }
    // Values below FLT_MIN become 0 in every channel (DESIGN.md §5: no
    // denormals; a mean of denormal radiance, say). Every sampler ends with it.
    void flushDenormals() {
        auto flush = [](std::vector<float>& v) {
            for (float& x : v)
                if (std::fpclassify(x) == FP_SUBNORMAL) x = 0.0f;
        };
        flush(rgb);
        for (auto& [name, v] : aovs) flush(v);
    }
};

}  // namespace kdar
