// exr_header_scan.h — a check of an EXR file's header before OpenEXR opens it.
//
// Why: OpenEXR 3.1 allocates what a header declares before it reads it — an
// attribute of a declared 1.8 GB in a 400-byte file is a 1.8 GB allocation
// (kdar_fuzz_exr found it; under ASan it took over 5 s), and the line-offset
// table and per-line tables are sized from the data window. So kdar walks the
// header itself first: every attribute's size must fit in the file, and the
// data window must be one kdar reads (at most kMaxImagePixels) before anything
// is sized from it.
//
// OpenEXR reads most attribute types by their fields, not by the size they
// declare (a float as 4 bytes, a chlist up to its empty name), so an attribute
// of a type it knows must be exactly as long as OpenEXR reads it: otherwise
// OpenEXR reads the rest of the header out of step with the file and takes
// bytes inside a value for the next attribute's size (up to 2 GiB, allocated
// before reading; kdar_fuzz_exr found 1.9 GB from 132 bytes).
//
// Then OpenEXR's own header parser (OpenEXRCore, which reads the header only)
// counts the chunks of pixel data the header declares: each needs an 8-byte
// entry in the offset table after the header and a chunk header of its own, so
// a file too short to hold them is refused before any table is allocated.
#pragma once

#include <cstdint>
#include <string>

namespace kdar {

// What readExr needs to know about the first part (the one Imf::InputFile reads).
struct ExrHeaderFacts {
    // Scan lines per chunk (1 to 256 by compression), or the tile height.
    std::int64_t rowsPerChunk = 1;
};

// Returns "" when the header of the EXR file at `path` can be handed to
// OpenEXR, else what is wrong: "not an OpenEXR file" (its magic number),
// "attribute 'x' declares 1852727656 bytes, but the file has 412", a data
// window beyond maxPixels, more chunks declared than the rest of the file can
// hold. The file is opened once and its first 64 KiB read (up to 16 MiB where
// the header is longer). `path` must already be known to
// be a readable file. When `facts` is given and the header is accepted, it
// receives the first part's layout.
std::string scanExrHeader(const std::string& path, std::uint64_t maxPixels, ExrHeaderFacts* facts = nullptr);

}  // namespace kdar
