// gzip_input.cpp — see gzip_input.h. zlib does the decoding (inflate with
// gzip framing); this file only bounds the output and words the errors.
#include "scene/gzip_input.h"

#include <zlib.h>

#include <algorithm>
#include <climits>

namespace kdar {

bool isGzip(const std::string& bytes) {
    return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
           static_cast<unsigned char>(bytes[1]) == 0x8b;
}

namespace {

struct Inflater {
    z_stream zs{};
    bool live = false;
    ~Inflater() {
        if (live) inflateEnd(&zs);
    }
};

}  // namespace

bool gunzip(const std::string& in, std::uint64_t limit, const std::string& limitName, std::string& out,
            std::string& why) {
    out.clear();
    Inflater inf;
    // 16 + MAX_WBITS: gzip framing only (header, CRC-32 and length checked by zlib).
    if (inflateInit2(&inf.zs, 16 + MAX_WBITS) != Z_OK) {
        why = "zlib could not start decompressing";
        return false;
    }
    inf.live = true;
    size_t consumed = 0;  // bytes of `in` fed so far
    // Output grows in steps, never past limit + 1 (one byte over proves "too big").
    const std::uint64_t cap = limit + 1;
    size_t produced = 0;
    while (true) {
        if (inf.zs.avail_in == 0 && consumed < in.size()) {
            const size_t n = std::min<size_t>(in.size() - consumed, UINT_MAX);
            inf.zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + consumed));
            inf.zs.avail_in = static_cast<uInt>(n);
            consumed += n;
        }
        if (produced == out.size()) {
            const std::uint64_t grow = std::max<std::uint64_t>(out.size(), 1 << 16);
            const std::uint64_t next = std::min<std::uint64_t>(out.size() + grow, cap);
            if (next == out.size()) {
                why = "it decompresses to more than " + limitName;
                return false;
            }
            out.resize(size_t(next));
        }
        const size_t room = std::min<size_t>(out.size() - produced, UINT_MAX);
        inf.zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
        inf.zs.avail_out = static_cast<uInt>(room);
        const int rc = inflate(&inf.zs, Z_NO_FLUSH);
        produced += room - inf.zs.avail_out;
        if (produced > limit) {
            why = "it decompresses to more than " + limitName;
            return false;
        }
        if (rc == Z_STREAM_END) {
            const size_t rest = size_t(inf.zs.avail_in) + (in.size() - consumed);
            if (rest == 0) break;
            // Another gzip member follows; anything else after the end is damage.
            const size_t at = in.size() - rest;
            if (!isGzip(in.substr(at, 2))) {
                why = "corrupt gzip data: " + std::to_string(rest) + " unexpected bytes after the end of the stream";
                return false;
            }
            inflateReset(&inf.zs);
            continue;
        }
        if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_STREAM_ERROR) {
            why = std::string("corrupt gzip data (") + (inf.zs.msg ? inf.zs.msg : "invalid stream") + ")";
            return false;
        }
        if (rc == Z_MEM_ERROR) {
            why = "out of memory while decompressing";
            return false;
        }
        // Z_BUF_ERROR (or Z_OK) with all input fed and room left: the stream stops early.
        if (inf.zs.avail_in == 0 && consumed == in.size() && inf.zs.avail_out > 0) {
            why = "truncated gzip data (the compressed stream ends early)";
            return false;
        }
    }
    out.resize(produced);
    return true;
}

}  // namespace kdar
