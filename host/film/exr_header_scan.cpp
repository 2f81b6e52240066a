// exr_header_scan.cpp — see exr_header_scan.h. The layout walked here is
// OpenEXR's: magic (4 bytes), version and flags (4), then per part a header of
// attributes "name\0type\0" + int32 size + value, ended by an empty name; a
// multi-part file ends its list of headers with one more empty name. The
// offset table follows: one uint64 per chunk of every part, then the chunks.
#include "film/exr_header_scan.h"

#include <fcntl.h>
#include <openexr.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "kdar/limits.h"

namespace kdar {

namespace {

constexpr std::uint32_t kMagic = 20000630;  // 76 2f 31 01
constexpr std::uint32_t kMultiPartFlag = 0x1000;
// What a header is first read as (most are a few hundred bytes).
constexpr std::size_t kFirstReadBytes = std::size_t(1) << 16;
// Longer than any header kdar or a renderer writes; a header is never read
// further than this (nor further than the file).
constexpr std::size_t kMaxHeaderBytes = std::size_t(1) << 24;

std::uint32_t le32(const unsigned char* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// What OpenEXR 3.1's reader of each fixed-size attribute type consumes,
// whatever size the attribute declares (TypedAttribute<T>::readValueFrom reads
// its value's fields, not `size` bytes). A declared size that differs leaves
// OpenEXR reading the rest of the header out of step with the file: the next
// "attribute" it reads begins inside a value, and its "size" is whatever four
// bytes lie there, up to 2 GiB, which OpenEXR allocates before reading
// (kdar_fuzz_exr, docs/fuzzing.md).
struct FixedType {
    const char* name;
    std::uint32_t size;
};
constexpr FixedType kFixedTypes[] = {
    {"box2f", 16},  {"box2i", 16},  {"chromaticities", 32}, {"compression", 1}, {"deepImageState", 1},
    {"double", 8},  {"envmap", 1},  {"float", 4},           {"int", 4},         {"keycode", 28},
    {"lineOrder", 1}, {"m33d", 72}, {"m33f", 36},           {"m44d", 128},      {"m44f", 64},
    {"rational", 8}, {"tiledesc", 9}, {"timecode", 8},      {"v2d", 16},        {"v2f", 8},
    {"v2i", 8},     {"v3d", 24},    {"v3f", 12},            {"v3i", 12},
};

// "" when OpenEXR reads exactly `size` bytes for a value of `type` starting at
// `v` (the walk has checked that they are in memory), else what is wrong.
std::string valueMismatch(const std::string& type, const unsigned char* v, std::uint32_t size) {
    for (const FixedType& t : kFixedTypes) {
        if (type == t.name) {
            if (size == t.size) return "";
            return "has " + std::to_string(size) + " bytes, but OpenEXR reads a " + type + " as " +
                   std::to_string(t.size);
        }
    }
    if (type == "chlist") {
        // Channels until an empty name: name (at most 255 characters and a
        // NUL), pixel type, pLinear and 3 reserved bytes, x and y sampling.
        std::uint64_t i = 0;
        while (true) {
            std::uint64_t n = 0;
            while (i + n < size && n <= 255 && v[i + n] != 0) ++n;
            if (i + n >= size || v[i + n] != 0)
                return "has a channel list that does not end within its " + std::to_string(size) + " bytes";
            if (n == 0) break;
            i += n + 1 + 16;
        }
        if (i + 1 != size)
            return "has " + std::to_string(size) + " bytes, but its channel list ends after " + std::to_string(i + 1);
        return "";
    }
    if (type == "floatvector" && size % 4 != 0)
        return "has " + std::to_string(size) + " bytes, not a whole number of floats";
    // OpenEXR 3.1 reads an idmanifest as 8 bytes and then size - 4 more.
    if (type == "idmanifest") return "is an idmanifest, which OpenEXR 3.1 reads 4 bytes past its end";
    // string: `size` bytes; stringvector and preview: OpenEXR checks their
    // contents against `size`; any other type is read as `size` opaque bytes.
    return "";
}

class Walker {
public:
    Walker(const std::vector<unsigned char>& bytes, std::uint64_t fileSize, std::uint64_t maxPixels)
        : b_(bytes), fileSize_(fileSize), maxPixels_(maxPixels) {}

    // One NUL-terminated string of at most 255 characters (OpenEXR's limit).
    bool cstring(std::string& out) {
        for (std::size_t i = pos_; i < b_.size() && i - pos_ <= 255; ++i)
            if (b_[i] == 0) {
                out.assign(reinterpret_cast<const char*>(&b_[pos_]), i - pos_);
                pos_ = i + 1;
                return true;
            }
        return false;
    }
    bool u32(std::uint32_t& v) {
        if (b_.size() - pos_ < 4) return false;
        v = le32(&b_[pos_]);
        pos_ += 4;
        return true;
    }
    bool atEndOfList() {
        if (pos_ < b_.size() && b_[pos_] == 0) {
            ++pos_;
            return true;
        }
        return false;
    }

    // Where the offset table begins once headers() has accepted them all.
    std::size_t end() const { return pos_; }

    std::string headers(bool multiPart) {
        while (true) {
            if (multiPart && atEndOfList()) return "";
            if (std::string why = header(); !why.empty()) return why;
            if (!multiPart) return "";
        }
    }

private:
    std::string header() {
        while (!atEndOfList()) {
            std::string name, type;
            std::uint32_t size = 0;
            if (!cstring(name) || !cstring(type) || !u32(size)) return "the header is truncated or malformed";
            if (std::uint64_t(size) > fileSize_ - pos_)
                return "attribute '" + name + "' declares " + std::to_string(size) + " bytes, but the file has " +
                       std::to_string(fileSize_);
            if (size > b_.size() - pos_) return "the header is longer than kdar reads";
            if (std::string why = valueMismatch(type, b_.data() + pos_, size); !why.empty())
                return "attribute '" + name + "' " + why;
            if (name == "dataWindow" && type == "box2i" && size == 16) {
                const std::int64_t x0 = std::int32_t(le32(&b_[pos_])), y0 = std::int32_t(le32(&b_[pos_ + 4]));
                const std::int64_t x1 = std::int32_t(le32(&b_[pos_ + 8])), y1 = std::int32_t(le32(&b_[pos_ + 12]));
                const std::int64_t w = x1 - x0 + 1, h = y1 - y0 + 1;
                if (w <= 0 || h <= 0 || std::uint64_t(w) > maxPixels_ / std::uint64_t(h))  // w * h may pass 2^63
                    return "unsupported data window " + std::to_string(w) + "x" + std::to_string(h);
            }
            pos_ += size;
        }
        return "";
    }

    const std::vector<unsigned char>& b_;
    std::uint64_t fileSize_;
    std::uint64_t maxPixels_;
    std::size_t pos_ = 8;
};

// OpenEXRCore reads the header from the bytes already in memory (the walk has
// shown that every header lies within them) and reports its errors here.
struct CoreSource {
    const std::vector<unsigned char>* bytes;
    std::uint64_t fileSize;
    std::string error;
};

std::int64_t coreRead(exr_const_context_t, void* user, void* buffer, std::uint64_t size, std::uint64_t offset,
                      exr_stream_error_func_ptr_t) {
    const std::vector<unsigned char>& b = *static_cast<CoreSource*>(user)->bytes;
    if (offset >= b.size()) return 0;
    const std::uint64_t n = std::min<std::uint64_t>(size, b.size() - offset);
    std::memcpy(buffer, b.data() + offset, std::size_t(n));
    return std::int64_t(n);
}

std::int64_t coreSize(exr_const_context_t, void* user) {
    return std::int64_t(static_cast<CoreSource*>(user)->fileSize);
}

void coreError(exr_const_context_t ctxt, exr_result_t code, const char* msg) {
    void* user = nullptr;
    if (exr_get_user_data(ctxt, &user) != EXR_ERR_SUCCESS || !user) return;
    std::string& error = static_cast<CoreSource*>(user)->error;
    if (error.empty()) error = msg && *msg ? msg : exr_get_error_code_as_string(code);
}

// The smallest chunk of each storage: its header (part number in a multi-part
// file; y, or tile x, y and levels; the packed size, and for deep data the
// packed sample-count table and unpacked sizes) plus its 8-byte table entry.
std::uint64_t minChunkBytes(exr_storage_t storage, bool multiPart) {
    std::uint64_t header = 8;
    if (storage == EXR_STORAGE_TILED) header = 20;
    if (storage == EXR_STORAGE_DEEP_SCANLINE) header = 28;
    if (storage == EXR_STORAGE_DEEP_TILED) header = 40;
    return 8 + header + (multiPart ? 4 : 0);
}

// Counts the chunks every part declares and checks that the bytes after the
// headers can hold them.
std::string checkChunks(const std::string& path, const std::vector<unsigned char>& bytes, std::uint64_t fileSize, std::size_t headerEnd,
                        bool multiPart, ExrHeaderFacts* facts) {
    CoreSource source{&bytes, fileSize, {}};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = coreError;
    init.user_data = &source;
    init.read_fn = coreRead;
    init.size_fn = coreSize;
    exr_context_t ctxt = nullptr;
    const auto coreFailed = [&](exr_result_t rc) {
        std::string why = source.error.empty() ? exr_get_error_code_as_string(rc) : source.error;
        if (ctxt) exr_finish(&ctxt);
        return "OpenEXR: " + why;
    };
    if (exr_result_t rc = exr_start_read(&ctxt, path.c_str(), &init); rc != EXR_ERR_SUCCESS) return coreFailed(rc);
    int parts = 0;
    if (exr_result_t rc = exr_get_count(ctxt, &parts); rc != EXR_ERR_SUCCESS) return coreFailed(rc);
    std::uint64_t chunks = 0, need = 0;
    for (int p = 0; p < parts; ++p) {
        exr_storage_t storage = EXR_STORAGE_SCANLINE;
        std::int32_t count = 0;
        if (exr_result_t rc = exr_get_storage(ctxt, p, &storage); rc != EXR_ERR_SUCCESS) return coreFailed(rc);
        if (exr_result_t rc = exr_get_chunk_count(ctxt, p, &count); rc != EXR_ERR_SUCCESS) return coreFailed(rc);
        if (count <= 0) {
            exr_finish(&ctxt);
            return "part " + std::to_string(p) + " declares no chunks of pixel data";
        }
        chunks += std::uint64_t(count);
        need += std::uint64_t(count) * minChunkBytes(storage, multiPart);
        if (p == 0 && facts) {
            std::int32_t lines = 1;
            std::uint32_t tileW = 0, tileH = 0;
            exr_tile_level_mode_t level;
            exr_tile_round_mode_t round;
            if (storage == EXR_STORAGE_SCANLINE || storage == EXR_STORAGE_DEEP_SCANLINE) {
                if (exr_get_scanlines_per_chunk(ctxt, p, &lines) == EXR_ERR_SUCCESS && lines > 0)
                    facts->rowsPerChunk = lines;
            } else if (exr_get_tile_descriptor(ctxt, p, &tileW, &tileH, &level, &round) == EXR_ERR_SUCCESS &&
                       tileH > 0) {
                facts->rowsPerChunk = tileH;
            }
        }
    }
    exr_finish(&ctxt);
    const std::uint64_t left = fileSize - headerEnd;
    if (need > left)
        return "the header declares " + std::to_string(chunks) + " chunk" + (chunks == 1 ? "" : "s") +
               " of pixel data, at least " + std::to_string(need) + " bytes with the offset table, but " +
               std::to_string(left) + " follow it: the file is truncated or its header is wrong";
    return "";
}

}  // namespace

std::string scanExrHeader(const std::string& path, std::uint64_t maxPixels, ExrHeaderFacts* facts) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::strerror(errno);
    struct stat st {};
    const bool sized = ::fstat(fd, &st) == 0;
    const std::uint64_t fileSize = sized && st.st_size > 0 ? std::uint64_t(st.st_size) : 0;
    // The first 64 KiB hold any ordinary header; only a header that does not
    // pass within them is read again, up to kMaxHeaderBytes.
    std::vector<unsigned char> bytes;
    std::string why;
    for (std::size_t want : {kFirstReadBytes, kMaxHeaderBytes}) {
        want = std::size_t(std::min<std::uint64_t>(fileSize, want));
        if (want <= bytes.size()) break;
        bytes.resize(want);
        std::size_t got = 0;
        while (got < want) {
            const ssize_t n = ::pread(fd, bytes.data() + got, want - got, off_t(got));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            got += std::size_t(n);
        }
        if (got < want) {
            ::close(fd);
            return "the header is truncated";
        }
        if (bytes.size() < 4 || le32(&bytes[0]) != kMagic) {
            ::close(fd);
            return "not an OpenEXR file";
        }
        if (bytes.size() < 8) {
            ::close(fd);
            return "the header is truncated";
        }
        const bool multiPart = (le32(&bytes[4]) & kMultiPartFlag) != 0;
        Walker walker(bytes, fileSize, maxPixels);
        why = walker.headers(multiPart);
        if (why.empty()) {
            ::close(fd);
            return checkChunks(path, bytes, fileSize, walker.end(), multiPart, facts);
        }
    }
    ::close(fd);
    return why.empty() ? "not an OpenEXR file" : why;
}

}  // namespace kdar
