// image.h — a rendered image: RGB plus named AOV channels, row-major, top row first.
#pragma once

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
};

}  // namespace kdar
