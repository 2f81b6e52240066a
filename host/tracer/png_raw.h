// png_raw.h — a PNG file's raw samples through libpng's low-level API, as
// pbrt-v4 reads textures: palette and grey expanded to RGB, alpha dropped (not
// composited), 16-bit samples kept, and no colour management (gAMA, sRGB and
// iCCP chunks ignored: the scene's "encoding" decides how values decode).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace kdar {

struct PngRaw {
    int width = 0, height = 0;
    int bitDepth = 8;                  // 8 or 16
    bool grey = false;                 // the file was grey (expanded to RGB)
    std::vector<std::uint16_t> rgb;    // width·height·3 samples, rows top first
};

// False with `why` set for data libpng cannot decode or an image beyond
// `maxPixels`; no exception crosses libpng's C frames.
bool readPngRaw(const std::string& bytes, std::uint64_t maxPixels, PngRaw& out, std::string& why);

}  // namespace kdar
