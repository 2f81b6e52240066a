// texture_images.h — an imagemap texture's file read into linear RGB texels:
// OpenEXR (linear unless the scene says otherwise) through kdar's EXR reader,
// PNG (sRGB unless the scene says otherwise; 8 or 16 bits, alpha dropped)
// through libpng — the two image libraries kdar already links; other formats
// are refused by name.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace kdar {

struct TextureImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  // linear, rows top first; a float texture's first channel in all three
    bool grey = false;       // the file had one grey channel
};

// Throws kdar::Error naming the texture's definition and the file.
TextureImage readTextureImage(const Texture& t);
// A light's image (goniometric, projection) by the same rules, PNG as sRGB;
// errors start with `where`.
TextureImage readLightImage(const std::string& path, const std::string& where);

}  // namespace kdar
