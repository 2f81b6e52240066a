// texture_images.cpp — see texture_images.h.
#include "tracer/texture_images.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "kdar/limits.h"
#include "scene/input_file.h"
#include "tracer/png_raw.h"

namespace kdar {

namespace {

// pbrt-v4's sRGB decoding (the IEC 61966-2-1 curve), in double.
double srgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

bool endsWith(std::string s, const std::string& suffix) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The raw samples (png_raw.cpp), decoded by the texture's encoding: sRGB by
// default for PNG (pbrt-v4's rule), else linear or a gamma; 8 or 16 bits.
TextureImage readPng(const std::string& path, const Texture& t, const std::string& where, const std::string& noun) {
    std::string bytes, why;
    if (!readInputFile(path, std::uint64_t(1) << 31, "kdar's limit of 2 GiB for a " + noun + " file", bytes, why))
        throw Error(where + ": cannot read " + noun + " \"" + path + "\": " + why);
    PngRaw raw;
    if (!readPngRaw(bytes, std::uint64_t(kMaxImagePixels), raw, why))
        throw Error(where + ": " + noun + " \"" + path + "\" cannot be decoded as PNG: " + why);
    const int levels = raw.bitDepth == 16 ? 65536 : 256;
    std::vector<float> lut(static_cast<std::size_t>(levels));
    for (int v = 0; v < levels; ++v) {
        const double x = v / double(levels - 1);
        switch (t.encoding) {
            case Texture::Encoding::Linear: lut[std::size_t(v)] = float(x); break;
            case Texture::Encoding::Gamma: lut[std::size_t(v)] = float(std::pow(x, double(t.gamma))); break;
            default: lut[std::size_t(v)] = float(srgbToLinear(x)); break;  // PNG's default, as pbrt's
        }
    }
    TextureImage img;
    img.width = raw.width;
    img.height = raw.height;
    img.grey = raw.grey;
    img.rgb.resize(raw.rgb.size());
    for (std::size_t i = 0; i < raw.rgb.size(); ++i) img.rgb[i] = lut[raw.rgb[i]];
    return img;
}

TextureImage readExrTexture(const std::string& path, const Texture& t, const std::string& where,
                            const std::string& noun) {
    Image e;
    bool grey = false;
    try {
        e = readExr(path, nullptr, kMaxImagePixels, &grey);
    } catch (const Error& err) {
        throw Error(where + ": " + noun + ": " + err.what());
    }
    TextureImage img;
    img.width = e.width;
    img.height = e.height;
    img.rgb = std::move(e.rgb);
    img.grey = grey;
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        const float v = img.rgb[i];
        if (!std::isfinite(v))
            throw Error(fmt::format("{}: {} \"{}\": texel ({}, {}) is {}: texels must be finite", where, noun, path,
                                    (i / 3) % size_t(img.width), (i / 3) / size_t(img.width), double(v)));
        // A linear file is taken as it is; an encoded one decoded (pbrt applies
        // an "encoding" to 8-bit data only; kdar to any, as asked).
        if (t.encoding == Texture::Encoding::SRGB) img.rgb[i] = float(srgbToLinear(std::max(v, 0.0f)));
        else if (t.encoding == Texture::Encoding::Gamma) img.rgb[i] = float(std::pow(std::max(v, 0.0f), t.gamma));
    }
    return img;
}

TextureImage readImageFile(const Texture& t, const std::string& where, const std::string& noun) {
    TextureImage img;
    if (endsWith(t.filename, ".png")) img = readPng(t.filename, t, where, noun);
    else if (endsWith(t.filename, ".exr")) img = readExrTexture(t.filename, t, where, noun);
    else
        throw Error(where + ": " + noun + " \"" + t.filename + "\": kdar reads .exr and .png " + noun +
                    "s (convert others, e.g. with oiiotool from Debian's openimageio-tools)");
    if (img.width <= 0 || img.height <= 0) throw Error(where + ": " + noun + " \"" + t.filename + "\" has no pixels");
    if (t.normalMap && img.grey)  // as pbrt-v4's "normal map image must contain R, G, and B channels"
        throw Error(where + ": " + noun + " \"" + t.filename + "\" is grey: a normal map needs R, G and B channels");
    // Negative texels stay (pbrt clamps after the bilinear blend, as texture.h
    // does); values below FLT_MIN become 0: no denormal reaches the devices.
    for (float& v : img.rgb)
        if (std::fabs(v) < std::numeric_limits<float>::min()) v = 0.0f;
    if (t.isFloat)
        for (size_t p = 0; p < img.rgb.size(); p += 3) img.rgb[p + 1] = img.rgb[p + 2] = img.rgb[p];
    return img;
}

}  // namespace

TextureImage readTextureImage(const Texture& t) {
    if (t.normalMap) return readImageFile(t, t.where + ": the material's \"normalmap\"", "normal map");
    return readImageFile(t, t.where + ": Texture \"" + t.name + "\"", "texture");
}

TextureImage readLightImage(const std::string& path, const std::string& where) {
    Texture t;
    t.kind = TextureKind::Image;
    t.filename = path;
    return readImageFile(t, where, "image");
}

}  // namespace kdar
