// exr_io.cpp — writeExr / readExr over OpenEXR 3.1. Output goes through an
// Imf::OStream on the AtomicOutput's descriptor, so that every write error
// (including those OpenEXR swallows in ~OutputFile) is seen before commit.
#include "film/exr_io.h"

#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <system_error>

#include "film/exr_header_scan.h"
#include "film/image_check.h"
#include "film/output_file.h"
#include "kdar/error.h"
#include "kdar/limits.h"

namespace kdar {
namespace {

constexpr const char* kRgbNames[3] = {"R", "G", "B"};

// An Imf::OStream that writes with pwrite at a tracked position and remembers
// any failure, because ~OutputFile writes the offset table and hides errors.
class FdOStream : public Imf::OStream {
public:
    FdOStream(int fd, const std::string& name) : Imf::OStream(name.c_str()), fd_(fd) {}
    void write(const char c[], int n) override {
        size_t left = size_t(n);
        while (left > 0) {
            ssize_t k = ::pwrite(fd_, c, left, off_t(pos_));
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) {
                error_ = k < 0 ? std::strerror(errno) : "short write";
                throw std::runtime_error("write failed: " + error_);
            }
            c += k;
            left -= size_t(k);
            pos_ += uint64_t(k);
        }
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = pos; }
    const std::string& error() const { return error_; }

private:
    int fd_;
    uint64_t pos_ = 0;
    std::string error_;
};

Imf::Header makeHeader(const std::string& path, const Image& img, ExrPixelType type,
                       const ExrMetadata& metadata) {
    Imf::Header header(img.width, img.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imf::PixelType rgbType = type == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
    for (const char* c : kRgbNames) header.channels().insert(c, Imf::Channel(rgbType));
    for (const auto& [name, values] : img.aovs) {
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    }
    for (const auto& [key, value] : metadata) {
        if (key.empty()) throw Error("cannot write '" + path + "': empty metadata key");
        if (header.find(key) != header.end()) {
            throw Error("cannot write '" + path + "': metadata key '" + key +
                        "' clashes with a standard EXR header attribute");
        }
        header.insert(key, Imf::StringAttribute(value));
    }
    return header;
}

// OutputFile does not convert FLOAT slices to HALF channels: for Half the
// caller passes `halves`, the RGB rounded to nearest half.
Imf::FrameBuffer makeFrameBuffer(const Image& img, const std::vector<Imath::half>& halves) {
    Imf::FrameBuffer fb;
    const size_t w = size_t(img.width);
    const bool half = !halves.empty();
    const size_t size = half ? sizeof(Imath::half) : sizeof(float);
    char* rgb = half ? reinterpret_cast<char*>(const_cast<Imath::half*>(halves.data()))
                     : reinterpret_cast<char*>(const_cast<float*>(img.rgb.data()));
    for (int c = 0; c < 3; ++c) {
        fb.insert(kRgbNames[c], Imf::Slice(half ? Imf::HALF : Imf::FLOAT, rgb + c * size,
                                           3 * size, 3 * size * w));
    }
    for (const auto& [name, values] : img.aovs) {
        char* base = reinterpret_cast<char*>(const_cast<float*>(values.data()));
        fb.insert(name, Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w));
    }
    return fb;
}

// readExr decodes this many pixels (rounded to whole chunks) at a time.
constexpr int64_t kReadStripPixels = int64_t(1) << 18;

// Grows `v` to `n` values on the way to `total`: capacity doubles (so that the
// copies stay linear) but never beyond `total`, which is reached exactly.
void growTo(std::vector<float>& v, size_t n, size_t total) {
    if (n > v.capacity()) v.reserve(std::min(total, std::max(n, 2 * v.capacity())));
    v.resize(n, 0.0f);
}

[[noreturn]] void cannotRead(const std::string& path, const std::string& what) {
    throw Error("cannot read '" + path + "': " + what);
}

}  // namespace

void writeExr(const std::string& path, const Image& img, ExrPixelType type,
              const ExrMetadata& metadata) {
    checkImageConsistent(img, "cannot write '" + path + "'");
    makeHeader(path, img, type, metadata);  // bad metadata is refused before any file is touched
    AtomicOutput out(path);
    writeExr(out, img, type, metadata);
    out.commit();
}

void writeExr(AtomicOutput& out, const Image& img, ExrPixelType type, const ExrMetadata& metadata) {
    const std::string& path = out.target();
    checkImageConsistent(img, "cannot write '" + path + "'");
    Imf::Header header = makeHeader(path, img, type, metadata);
    std::vector<Imath::half> halves;
    if (type == ExrPixelType::Half) halves.assign(img.rgb.begin(), img.rgb.end());
    Imf::FrameBuffer fb = makeFrameBuffer(img, halves);

    FdOStream os(out.fd(), out.tempPath());
    try {
        Imf::OutputFile file(os, header);
        file.setFrameBuffer(fb);
        file.writePixels(img.height);
    } catch (const std::exception& e) {
        out.fail(std::string("OpenEXR: ") + e.what());
    }
    if (!os.error().empty()) out.fail("write failed: " + os.error());
}

Image readExr(const std::string& path, ExrMetadata* metadata, std::uint64_t maxPixels, bool* greyOut) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) cannotRead(path, "no such file");
    if (fs::is_directory(st)) cannotRead(path, "it is a directory");
    if (::access(path.c_str(), R_OK) != 0) cannotRead(path, std::strerror(errno));
    // "not an OpenEXR file" by its magic number; then the header, because
    // OpenEXR sizes allocations from it before reading (exr_header_scan.h).
    ExrHeaderFacts facts;
    if (std::string why = scanExrHeader(path, maxPixels, &facts); !why.empty()) cannotRead(path, why);

    try {
        Imf::InputFile file(path.c_str());
        const Imf::Header& header = file.header();
        const Imath::Box2i dw = header.dataWindow();
        const int64_t w = int64_t(dw.max.x) - dw.min.x + 1;
        const int64_t h = int64_t(dw.max.y) - dw.min.y + 1;
        if (w <= 0 || h <= 0 || uint64_t(w) > maxPixels / uint64_t(h)) {
            cannotRead(path, "unsupported data window " + std::to_string(w) + "x" +
                                 std::to_string(h));
        }
        // The channels kdar stores, each a destination of `stride` floats per pixel.
        struct Target {
            std::string name;
            std::vector<float>* values;
            size_t offset, stride;
        };
        Image img;
        img.width = static_cast<int>(w);
        img.height = static_cast<int>(h);
        std::vector<Target> targets;
        bool found[3] = {false, false, false};
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            const std::string name = it.name();
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1) {
                cannotRead(path, "channel '" + name + "' is subsampled (unsupported)");
            }
            int rgbIndex = -1;
            for (int c = 0; c < 3; ++c) {
                if (name == kRgbNames[c]) rgbIndex = c;
            }
            if (rgbIndex >= 0) {
                found[rgbIndex] = true;
                targets.push_back({name, &img.rgb, size_t(rgbIndex), 3});
            } else {
                targets.push_back({name, &img.aovs[name], 0, 1});
            }
        }
        // A grey image (pbrt reads one channel of it: a float texture, a
        // goniometric light): channel Y, or the only channel, in all three.
        bool grey = false;
        if (targets.size() == 1 || (!found[0] && !found[1] && !found[2])) {
            for (Target& t : targets)
                if (t.name == "Y" || targets.size() == 1) {
                    img.aovs.erase(t.name);
                    t.values = &img.rgb;
                    t.offset = 0;
                    t.stride = 3;
                    grey = true;
                    break;
                }
        }
        for (int c = 0; c < 3 && !grey; ++c) {
            if (!found[c]) {
                cannotRead(path, std::string("no '") + kRgbNames[c] +
                                     "' channel (kdar needs R, G and B, or one grey channel: Y or the only one)");
            }
        }
        // The header alone does not show that the pixel data is there: a few
        // hundred bytes may declare 2^28 pixels. So the image grows by strips
        // of whole chunks as they decode, and a file that ends early or lies
        // costs memory for what it holds, not for what its header declares.
        const int64_t chunk = std::max<int64_t>(1, facts.rowsPerChunk);
        int64_t strip = std::max<int64_t>(1, kReadStripPixels / w);
        if (chunk <= strip) strip -= strip % chunk;  // whole chunks: each is decoded once
        for (int64_t y = 0; y < h; y += strip) {
            const int64_t rows = std::min(strip, h - y);
            Imf::FrameBuffer fb;
            for (const Target& t : targets) {
                growTo(*t.values, size_t((y + rows) * w) * t.stride, size_t(h * w) * t.stride);
                // The slice's origin is this strip's first row: it addresses rows y.. only.
                float* first = t.values->data() + size_t(y * w) * t.stride + t.offset;
                fb.insert(t.name, Imf::Slice::Make(Imf::FLOAT, first, Imath::V2i(dw.min.x, dw.min.y + int(y)), w,
                                                   rows, t.stride * sizeof(float),
                                                   t.stride * sizeof(float) * size_t(w)));
            }
            file.setFrameBuffer(fb);
            try {
                file.readPixels(dw.min.y + int(y), dw.min.y + int(y + rows - 1));
            } catch (const std::exception& e) {
                cannotRead(path, "the pixel data of scan lines " + std::to_string(dw.min.y + y) + ".." +
                                     std::to_string(dw.min.y + y + rows - 1) + " (of " +
                                     std::to_string(dw.min.y) + ".." + std::to_string(dw.max.y) +
                                     ") is missing or corrupt: OpenEXR: " + e.what());
            }
        }
        if (grey)
            for (size_t p = 0; p < img.rgb.size(); p += 3) img.rgb[p + 1] = img.rgb[p + 2] = img.rgb[p];
        if (greyOut) *greyOut = grey;
        if (metadata) {
            metadata->clear();
            for (auto it = header.begin(); it != header.end(); ++it) {
                if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
                    (*metadata)[it.name()] = s->value();
                }
            }
        }
        return img;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        cannotRead(path, std::string("OpenEXR: ") + e.what());
    }
}

}  // namespace kdar
