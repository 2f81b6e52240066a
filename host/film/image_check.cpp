// image_check.cpp — checkImageConsistent.
#include "film/image_check.h"

#include "kdar/error.h"

namespace kdar {

void checkImageConsistent(const Image& img, const std::string& context) {
    auto fail = [&](const std::string& what) { throw Error(context + ": " + what); };
    if (img.width <= 0 || img.height <= 0) {
        fail("image size " + std::to_string(img.width) + "x" + std::to_string(img.height) +
             " is empty or negative");
    }
    const size_t n = img.pixelCount();
    if (img.rgb.size() != n * 3) {
        fail("RGB buffer holds " + std::to_string(img.rgb.size()) + " values, expected " +
             std::to_string(n * 3) + " for " + std::to_string(img.width) + "x" +
             std::to_string(img.height));
    }
    for (const auto& [name, values] : img.aovs) {
        if (name.empty()) fail("an AOV channel has an empty name");
        if (name == "R" || name == "G" || name == "B") {
            fail("AOV channel '" + name + "' clashes with the RGB channels");
        }
        if (values.size() != n) {
            fail("AOV channel '" + name + "' holds " + std::to_string(values.size()) +
                 " values, expected " + std::to_string(n));
        }
    }
}

}  // namespace kdar
