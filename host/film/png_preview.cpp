// png_preview.cpp — tone mapping and libpng's simplified write-to-memory API;
// the encoded bytes then go through AtomicOutput.
#include "film/png_preview.h"

#include <png.h>

#include <cmath>
#include <vector>

#include "film/image_check.h"
#include "film/output_file.h"
#include "kdar/error.h"

namespace kdar {

uint8_t toSrgb8(float linear) {
    double v = double(linear);  // exposure 1
    if (!(v > 0.0)) return 0;   // also NaN
    if (v >= 1.0) return 255;
    double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    return uint8_t(std::lround(255.0 * s));
}

void writePngPreview(const std::string& path, const Image& img) {
    checkImageConsistent(img, "cannot write '" + path + "'");
    AtomicOutput out(path);
    writePngPreview(out, img);
    out.commit();
}

void writePngPreview(AtomicOutput& out, const Image& img) {
    const std::string context = "cannot write '" + out.target() + "'";
    checkImageConsistent(img, context);
    std::vector<uint8_t> pixels(img.rgb.size());
    for (size_t i = 0; i < img.rgb.size(); ++i) pixels[i] = toSrgb8(img.rgb[i]);

    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(img.width);
    image.height = png_uint_32(img.height);
    image.format = PNG_FORMAT_RGB;
    png_alloc_size_t size = 0;
    if (!png_image_write_to_memory(&image, nullptr, &size, 0, pixels.data(), 0, nullptr)) {
        std::string msg = image.message;
        png_image_free(&image);
        throw Error(context + ": libpng: " + msg);
    }
    std::vector<uint8_t> encoded(size);
    if (!png_image_write_to_memory(&image, encoded.data(), &size, 0, pixels.data(), 0,
                                   nullptr)) {
        std::string msg = image.message;
        png_image_free(&image);
        throw Error(context + ": libpng: " + msg);
    }
    png_image_free(&image);

    out.writeAll(encoded.data(), size);
}

}  // namespace kdar
