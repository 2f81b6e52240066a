// png_preview.h — an 8-bit sRGB PNG preview of a rendered image (host-only,
// never compared bitwise). Tone map: exposure 1, NaN → 0, clamp to [0,1],
// sRGB transfer curve, round to nearest. Written atomically like the EXR.
#pragma once

#include <cstdint>
#include <string>

#include "kdar/image.h"

namespace kdar {

class AtomicOutput;

// One linear value → 8-bit sRGB code (0.5 → 188).
uint8_t toSrgb8(float linear);

// Writes an 8-bit RGB PNG of img's RGB channels. Throws kdar::Error naming
// `path` on an inconsistent image or a failed write; then no temp file
// remains and an existing file at `path` is untouched.
void writePngPreview(const std::string& path, const Image& img);
// The same into an output of an OutputSet: written, not yet committed.
void writePngPreview(AtomicOutput& out, const Image& img);

}  // namespace kdar
