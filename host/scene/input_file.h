// input_file.h — reads one whole scene input (scene text, an Include, a PLY
// file) with a size limit, refusing anything that is not a regular file;
// readInput also inflates gzip-compressed inputs.
//
// Why: a FIFO or a terminal given as a scene blocks forever, /dev/zero never
// ends, and an unbounded read lets a hostile scene exhaust memory before any
// parsing starts. So the file is opened without waiting (O_NONBLOCK), checked
// with fstat on that open descriptor (no window for the path to change in
// between) and read only up to the size it had then. The limits are kdar's
// documented input limits (docs/scene-format.md, "Input limits").
#pragma once

#include <cstdint>
#include <string>

namespace kdar {

// The scene file and all its Includes together.
constexpr std::uint64_t kMaxSceneTextBytes = std::uint64_t(1) << 30;  // 1 GiB
constexpr std::uint64_t kMaxSpectrumFileBytes = std::uint64_t(1) << 20;  // 1 MiB: a .spd file
// One PLY file (its declared element counts are checked against its size too).
constexpr std::uint64_t kMaxPlyBytes = std::uint64_t(2) << 30;  // 2 GiB

// Reads the regular file at `path` into `out` when it holds at most `limit`
// bytes. Otherwise returns false with `why` saying what the path is or why it
// could not be read, e.g. "it is a FIFO (named pipe), not a regular file" or
// "it is 2147483650 bytes, over <limitName>"; `out` is then unspecified.
bool readInputFile(const std::string& path, std::uint64_t limit, const std::string& limitName, std::string& out,
                   std::string& why);

// readInputFile, then gzip data (magic bytes 1f 8b, whatever the name) is
// inflated within the same `limit` (gzip_input.h). `why` then says e.g. "the
// file is gzip-compressed, but the compressed data is truncated ...".
bool readInput(const std::string& path, std::uint64_t limit, const std::string& limitName, std::string& out,
               std::string& why);

// "1 GiB", "2 GiB", or a byte count: how messages and docs name a limit.
std::string formatByteLimit(std::uint64_t bytes);

}  // namespace kdar
