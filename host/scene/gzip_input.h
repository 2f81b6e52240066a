// gzip_input.h — gzip-compressed scene inputs (.pbrt.gz, .ply.gz), through zlib.
//
// Why: real pbrt-v4 scenes ship their meshes and big Include files gzipped, and
// pbrt reads them as they are. A file is gzip when it starts with the gzip magic
// bytes 1f 8b — whatever its name says — so a renamed file still works and a
// ".gz" name on plain text is no error. Decompression is bounded: a small
// hostile file can inflate without end (a "zip bomb"), so the output may not
// exceed the same limit the reader applies to an uncompressed file.
#pragma once

#include <cstdint>
#include <string>

namespace kdar {

// The data starts with the gzip magic bytes.
bool isGzip(const std::string& bytes);

// Inflates every gzip member of `in` (concatenated members are one stream, as
// gzip(1) reads them) into `out`. Returns false with `why` when the data is
// corrupt or truncated, or when it inflates to more than `limit` bytes
// ("it decompresses to more than <limitName>"); `out` is then unspecified.
bool gunzip(const std::string& in, std::uint64_t limit, const std::string& limitName, std::string& out,
            std::string& why);

}  // namespace kdar
