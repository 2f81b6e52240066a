// exr_io.h — OpenEXR output and input of kdar images.
//
// Channels: R, G, B (HALF or FLOAT, chosen per write) plus one FLOAT channel
// per Image::aovs entry under its own name ("spp", "weight", "subspace",
// "error", ...). Scanline file, ZIP compression (lossless), data window
// (0,0)-(w-1,h-1), top row first. Writes are atomic (film/output_file.h).
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "kdar/image.h"
#include "kdar/limits.h"

namespace kdar {

class AtomicOutput;

enum class ExrPixelType { Half, Float };

// Header string attributes, e.g. {"kdar:sampler", "kdtree"}.
using ExrMetadata = std::map<std::string, std::string>;

// Writes `img` to `path` atomically. Throws kdar::Error naming `path` when the
// image is inconsistent (checked before any file is touched), a metadata key
// is empty or clashes with a standard header attribute, or the write fails;
// then no temp file remains and an existing file at `path` is untouched.
// Half: values are rounded to nearest half; |v| > 65504 becomes ±inf.
void writeExr(const std::string& path, const Image& img,
              ExrPixelType type = ExrPixelType::Float, const ExrMetadata& metadata = {});
// The same into an output of an OutputSet: written, not yet committed.
void writeExr(AtomicOutput& out, const Image& img, ExrPixelType type = ExrPixelType::Float,
              const ExrMetadata& metadata = {});

// Reads R, G, B into rgb and every other channel into aovs (as float, any
// stored type). When `metadata` is given it receives every string attribute.
// Throws kdar::Error naming `path` for a missing, unreadable, non-EXR or
// truncated file, a file without R, G or B, or subsampled channels; for pixel
// data that is missing or corrupt the message names the scan lines.
// maxPixels bounds the data window: kdar's own limit by default. The image
// grows in strips of about 2^18 pixels as they decode, so a file whose header
// declares more than it holds costs memory for what it holds (at most the
// compression's expansion of it), not for the declared window.
// `grey`, when given, says whether the file's one grey channel filled R, G and B.
Image readExr(const std::string& path, ExrMetadata* metadata = nullptr, std::uint64_t maxPixels = kMaxImagePixels,
              bool* grey = nullptr);

}  // namespace kdar
