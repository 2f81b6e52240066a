// exr_bounds_test.cpp — readExr against files whose header promises more than
// the file holds (issue 12): a few KiB declaring a 16384x16384 data window
// must be refused with an error naming the file, and `kdar compare` must not
// grow beyond what the file really contains. And, because readExr decodes in
// strips, it must read every layout OpenEXR writes (compressions, tiles, line
// orders, offset data windows, HALF and AOV channels) exactly as a
// whole-image Imf::InputFile read does.
#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIDManifest.h>
#include <ImfIDManifestAttribute.h>
#include <ImfInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <ImfTiledOutputPart.h>
#include <half.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::TempDir;

namespace {

constexpr int kSide = 16384;  // 2^28 pixels: kMaxImagePixels, 3 GiB of RGB floats

struct MeasuredRun {
    int exitCode = -1;
    std::string output;  // stdout and stderr together
    long maxRssKiB = 0;  // the child's peak resident set (getrusage via wait4)
};

// Runs the kdar binary with `args` in a child process and reports its peak
// memory. Linux counts in a child's peak the pages it shared with this process
// between fork and exec, so the heap this process no longer uses is given back
// first (malloc_trim), and callers compare with a baseline run made just before.
MeasuredRun runKdarMeasured(const std::vector<std::string>& args) {
    ::malloc_trim(0);
    int fds[2];
    if (::pipe(fds) != 0) return {};
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(fds[1], 1);
        ::dup2(fds[1], 2);
        ::close(fds[0]);
        ::close(fds[1]);
        std::vector<char*> argv{const_cast<char*>(KDAR_CLI)};
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(KDAR_CLI, argv.data());
        ::_exit(127);
    }
    ::close(fds[1]);
    MeasuredRun run;
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) run.output.append(buf, size_t(n));
    ::close(fds[0]);
    int status = 0;
    struct rusage usage {};
    if (::wait4(pid, &status, 0, &usage) != pid) return run;
    run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.maxRssKiB = usage.ru_maxrss;
    return run;
}

// The peak memory of `kdar compare` on a small valid pair: the process's own size.
long baselineRssKiB(const TempDir& dir) {
    const std::string small = dir.file("small.exr");
    writeExr(small, Image(4, 4));
    return runKdarMeasured({"compare", small, small}).maxRssKiB;
}

std::string readAll(const std::string& path) { return kdar::test::readBytes(path); }

void writeAll(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

template <typename T>
T load(const std::string& b, size_t at) {
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);
    return v;
}

template <typename T>
void store(std::string& b, size_t at, T v) {
    std::memcpy(&b[at], &v, sizeof v);
}

// Where the value of the header attribute `name` of type `type` begins.
size_t attributeValue(const std::string& bytes, const std::string& name, const std::string& type) {
    const std::string key = name + '\0' + type + '\0';
    const size_t at = bytes.find(key);
    EXPECT_NE(at, std::string::npos) << name;
    return at == std::string::npos ? 0 : at + key.size() + 4;
}

// A real kdar EXR of kSide x `rows` (ZIP: chunks of 16 scan lines), rewritten
// so that its header declares kSide x kSide: the offset table gets one entry
// per chunk of the larger window, those beyond the real chunks pointing where
// they would lie, and the file ends after `keptChunks` real chunks, as a copy
// cut short would. Returns the bytes.
std::string liarFile(const std::string& path, int rows, int keptChunks) {
    writeExr(path, Image(kSide, rows));
    const std::string real = readAll(path);
    const size_t dw = attributeValue(real, "dataWindow", "box2i");
    const size_t dispw = attributeValue(real, "displayWindow", "box2i");
    EXPECT_EQ(load<std::int32_t>(real, dw + 12), rows - 1);
    // The offset table begins after the header; its first entry is the first
    // chunk, which begins right after the table of rows/16 entries.
    const int realChunks = rows / 16;
    size_t tableAt = 0;
    for (size_t at = 8; at + 8 <= real.size(); ++at) {
        if (load<std::uint64_t>(real, at) == at + 8u * realChunks) {
            tableAt = at;
            break;
        }
    }
    EXPECT_GT(tableAt, 0u);
    std::vector<std::uint64_t> offsets;
    for (int i = 0; i < realChunks; ++i) offsets.push_back(load<std::uint64_t>(real, tableAt + 8 * i));
    std::string out = real.substr(0, tableAt);
    store<std::int32_t>(out, dw + 12, kSide - 1);
    store<std::int32_t>(out, dispw + 12, kSide - 1);
    const int chunks = kSide / 16;
    const std::uint64_t shift = 8u * (chunks - realChunks);
    const std::uint64_t chunkBytes = offsets[1] - offsets[0];
    for (int i = 0; i < chunks; ++i) {
        const std::uint64_t o = i < realChunks ? offsets[i] + shift : offsets[0] + shift + chunkBytes * i;
        out.append(reinterpret_cast<const char*>(&o), 8);
    }
    const size_t dataEnd = keptChunks < realChunks ? offsets[keptChunks] : real.size();
    out += real.substr(offsets[0], dataEnd - offsets[0]);
    return out;
}

}  // namespace

// A header declaring 16384x16384 (1024 ZIP chunks) followed by its offset
// table but no pixel data: 8 KiB that used to cost 3 GiB of zeroed image
// before OpenEXR reported the missing data. Now the chunk count is
// checked against the bytes after the header before anything is allocated.
TEST(ExrBounds, HeaderDeclaringMoreChunksThanTheFileHoldsIsRefusedUpFront) {
    TempDir dir("kdar-exr-bounds");
    const std::string path = dir.file("liar.exr");
    writeAll(path, liarFile(path, 32, 0));

    const long base = baselineRssKiB(dir);
    const MeasuredRun run = runKdarMeasured({"compare", path, path});
    std::printf("kdar compare on %zu bytes: peak RSS %ld KiB (%ld KiB on a 4x4 pair)\n", readAll(path).size(),
                run.maxRssKiB, base);
    EXPECT_EQ(run.exitCode, 1) << run.output;
    EXPECT_EQ(run.output.rfind("kdar: error: cannot read '" + path + "': the header declares 1024 chunks", 0), 0u)
        << run.output;
    EXPECT_LT(run.maxRssKiB - base, 32 * 1024) << "kdar compare grew to " << run.maxRssKiB << " KiB (baseline "
                                               << base << " KiB) for a " << readAll(path).size() << "-byte file";

    try {
        readExr(path);
        FAIL() << "a file without its pixel data was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(m, "cannot read '" + path + "': the header declares 1024 chunks of pixel data, at least 16384 "
                     "bytes with the offset table, but 8192 follow it: the file is truncated or its header is wrong");
    }
}

// The same header with real pixel data for its first 64 rows (4 chunks), then
// cut inside the fifth chunk: the file passes the chunk-count check, and the
// image grows only as the strips that are there decode. The error names the
// first scan lines that are missing; peak memory is that of 64 rows (12 MiB),
// not of 16384.
TEST(ExrBounds, TruncatedPixelDataCostsMemoryForWhatTheFileHolds) {
    TempDir dir("kdar-exr-bounds");
    const std::string path = dir.file("cut.exr");
    {
        std::string bytes = liarFile(path, 96, 5);
        bytes.resize(bytes.size() - 100);  // the fifth chunk, cut short
        ASSERT_GT(bytes.size(), 1024u * 16u + 1024u) << "the file must hold its chunk table and chunk headers";
        writeAll(path, bytes);
    }

    const long base = baselineRssKiB(dir);
    const MeasuredRun run = runKdarMeasured({"compare", path, path});
    std::printf("kdar compare on %zu bytes: peak RSS %ld KiB (%ld KiB on a 4x4 pair)\n", readAll(path).size(),
                run.maxRssKiB, base);
    EXPECT_EQ(run.exitCode, 1) << run.output;
    EXPECT_EQ(run.output.rfind("kdar: error: cannot read '" + path + "': the pixel data of scan lines 64..79", 0),
              0u)
        << run.output;
    EXPECT_LT(run.maxRssKiB - base, 96 * 1024) << "kdar compare grew to " << run.maxRssKiB << " KiB (baseline "
                                               << base << " KiB) for a " << readAll(path).size() << "-byte file";

    try {
        readExr(path);
        FAIL() << "a truncated file was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("cannot read '" + path + "': the pixel data of scan lines 64..79 (of 0..16383) is missing "
                          "or corrupt: OpenEXR: ",
                          0),
                  0u)
            << m;
    }
}

// A chunk table whose entries point at garbage (the sizes add up, the chunks
// are not there): an error at the first strip.
TEST(ExrBounds, ChunksThatAreNotThereAreAnErrorAtTheFirstStrip) {
    TempDir dir("kdar-exr-bounds");
    const std::string path = dir.file("past_end.exr");
    std::string bytes = liarFile(path, 32, 0);
    bytes.append(1024 * 16, '\xff');
    writeAll(path, bytes);
    try {
        readExr(path);
        FAIL() << "a file without its pixel data was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("cannot read '" + path + "': the pixel data of scan lines 0..15 (of 0..16383)", 0), 0u) << m;
    }
}

namespace {

// A value per pixel and channel that no two pixels share.
float pattern(int x, int y, int c) { return float(x) * 0.25f - float(y) * 3.5f + float(c) * 1000.0f + 0.125f; }

struct Layout {
    const char* what;
    Imath::Box2i dataWindow;
    Imf::Compression compression;
    Imf::LineOrder order;
    int tileW = 0, tileH = 0;  // 0: scan lines
    Imf::PixelType rgbType = Imf::FLOAT;
};

// Writes R, G, B and one FLOAT AOV "Z" with OpenEXR directly.
void writeLayout(const std::string& path, const Layout& l) {
    Imf::Header header(l.dataWindow, l.dataWindow);
    header.compression() = l.compression;
    header.lineOrder() = l.order;
    const char* names[4] = {"R", "G", "B", "Z"};
    for (int c = 0; c < 4; ++c) header.channels().insert(names[c], Imf::Channel(c < 3 ? l.rgbType : Imf::FLOAT));
    const int w = l.dataWindow.max.x - l.dataWindow.min.x + 1, h = l.dataWindow.max.y - l.dataWindow.min.y + 1;
    std::vector<std::vector<float>> f(4, std::vector<float>(size_t(w) * h));
    std::vector<std::vector<half>> hv(3, std::vector<half>(size_t(w) * h));
    for (int c = 0; c < 4; ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                f[c][size_t(y) * w + x] = pattern(x, y, c);
                if (c < 3) hv[c][size_t(y) * w + x] = half(pattern(x, y, c) * 0.001f);
            }
    Imf::FrameBuffer fb;
    for (int c = 0; c < 4; ++c) {
        const bool isHalf = c < 3 && l.rgbType == Imf::HALF;
        const void* base = isHalf ? static_cast<const void*>(hv[c].data()) : f[c].data();
        const size_t size = isHalf ? sizeof(half) : sizeof(float);
        fb.insert(names[c], Imf::Slice::Make(isHalf ? Imf::HALF : Imf::FLOAT, base, l.dataWindow, size, size * w));
    }
    if (l.tileW > 0) {
        header.setTileDescription(Imf::TileDescription(l.tileW, l.tileH, Imf::ONE_LEVEL));
        Imf::TiledOutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
    } else {
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(h);
    }
}

// The whole data window in one readPixels call, every channel as FLOAT.
std::vector<std::vector<float>> readWhole(const std::string& path, int& w, int& h) {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    w = dw.max.x - dw.min.x + 1;
    h = dw.max.y - dw.min.y + 1;
    const char* names[4] = {"R", "G", "B", "Z"};
    std::vector<std::vector<float>> out(4, std::vector<float>(size_t(w) * h));
    Imf::FrameBuffer fb;
    for (int c = 0; c < 4; ++c)
        fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, out[c].data(), dw, sizeof(float), sizeof(float) * w));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return out;
}

}  // namespace

// readExr decodes in strips of about 2^18 pixels (whole chunks where a chunk
// is smaller): images of several strips, strips that cut through a tile row or
// a DWAB chunk of 256 lines, decreasing and random line order and an offset
// data window all read as one whole-image read does, bit for bit.
TEST(ExrBounds, StripReadsMatchAWholeImageReadForEveryLayout) {
    TempDir dir("kdar-exr-bounds");
    const Imath::Box2i wide(Imath::V2i(0, 0), Imath::V2i(999, 700));
    const Imath::Box2i offset(Imath::V2i(-37, 12), Imath::V2i(1500, 411));
    const Layout layouts[] = {
        {"zip", wide, Imf::ZIP_COMPRESSION, Imf::INCREASING_Y},
        {"none, decreasing y, offset window", offset, Imf::NO_COMPRESSION, Imf::DECREASING_Y},
        {"zips half", offset, Imf::ZIPS_COMPRESSION, Imf::INCREASING_Y, 0, 0, Imf::HALF},
        {"piz", wide, Imf::PIZ_COMPRESSION, Imf::INCREASING_Y},
        {"rle", offset, Imf::RLE_COMPRESSION, Imf::INCREASING_Y},
        {"pxr24", wide, Imf::PXR24_COMPRESSION, Imf::INCREASING_Y},
        {"b44 half", offset, Imf::B44_COMPRESSION, Imf::INCREASING_Y, 0, 0, Imf::HALF},
        {"dwab (256-line chunks)", wide, Imf::DWAB_COMPRESSION, Imf::INCREASING_Y},
        {"tiled 64x64", wide, Imf::ZIP_COMPRESSION, Imf::INCREASING_Y, 64, 64},
        {"tiled 100x300, random y, offset window", offset, Imf::PIZ_COMPRESSION, Imf::RANDOM_Y, 100, 300},
    };
    for (const Layout& l : layouts) {
        SCOPED_TRACE(l.what);
        const std::string path = dir.file("layout.exr");
        writeLayout(path, l);
        int w = 0, h = 0;
        const std::vector<std::vector<float>> whole = readWhole(path, w, h);
        const Image img = readExr(path);
        ASSERT_EQ(img.width, w);
        ASSERT_EQ(img.height, h);
        ASSERT_EQ(img.rgb.size(), size_t(w) * h * 3);
        ASSERT_EQ(img.aovs.size(), 1u);
        const std::vector<float>& z = img.aovs.at("Z");
        ASSERT_EQ(z.size(), size_t(w) * h);
        size_t differ = 0;
        for (size_t p = 0; p < size_t(w) * h; ++p) {
            for (int c = 0; c < 3; ++c) differ += std::memcmp(&img.rgb[3 * p + c], &whole[c][p], 4) != 0;
            differ += std::memcmp(&z[p], &whole[3][p], 4) != 0;
        }
        EXPECT_EQ(differ, 0u);
        // And the pattern is really there (the whole-image read is not trivially empty).
        EXPECT_EQ(z[size_t(h - 1) * w + (w - 1)], pattern(w - 1, h - 1, 3));
    }
}

// A two-part file (a scan-line part, then a tiled one): the chunk check counts
// both parts' chunks after the list of headers, and readExr reads part 0.
TEST(ExrBounds, MultiPartFilesPassTheChunkCheckAndReadTheirFirstPart) {
    TempDir dir("kdar-exr-bounds");
    const std::string path = dir.file("two_parts.exr");
    const int w = 300, h = 200;
    std::vector<float> values(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) values[size_t(y) * w + x] = pattern(x, y, 0);
    std::vector<Imf::Header> headers(2, Imf::Header(w, h));
    for (int p = 0; p < 2; ++p) {
        headers[p].setName(p == 0 ? "beauty" : "tiles");
        headers[p].compression() = Imf::ZIP_COMPRESSION;
        for (const char* c : {"R", "G", "B"}) headers[p].channels().insert(c, Imf::Channel(Imf::FLOAT));
    }
    headers[0].setType(Imf::SCANLINEIMAGE);
    headers[1].setType(Imf::TILEDIMAGE);
    headers[1].setTileDescription(Imf::TileDescription(32, 32, Imf::MIPMAP_LEVELS));
    {
        Imf::MultiPartOutputFile out(path.c_str(), headers.data(), 2);
        Imf::FrameBuffer fb;
        for (const char* c : {"R", "G", "B"})
            fb.insert(c, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(values.data()), sizeof(float),
                                    sizeof(float) * w));
        Imf::OutputPart beauty(out, 0);
        beauty.setFrameBuffer(fb);
        beauty.writePixels(h);
        Imf::TiledOutputPart tiles(out, 1);
        tiles.setFrameBuffer(fb);
        for (int level = 0; level < tiles.numLevels(); ++level)
            tiles.writeTiles(0, tiles.numXTiles(level) - 1, 0, tiles.numYTiles(level) - 1, level);
    }
    const Image img = readExr(path);
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, h);
    for (size_t p = 0; p < values.size(); ++p) {
        ASSERT_EQ(img.rgb[3 * p], values[p]) << p;
        ASSERT_EQ(img.rgb[3 * p + 2], values[p]) << p;
    }
    // Cut inside part 1's chunks: part 0, all that kdar reads, is still whole.
    const std::string bytes = readAll(path);
    writeAll(path, bytes.substr(0, bytes.size() * 3 / 4));
    EXPECT_EQ(readExr(path).rgb, img.rgb);
    // Cut inside part 0's chunks, and right after the headers: 13 scan-line
    // chunks and 103 tiles of 9 levels, 20 and 32 bytes each at least.
    const std::pair<size_t, std::string> cuts[] = {
        {bytes.size() / 10, "the pixel data of scan lines 0..199 (of 0..199) is missing or corrupt"},
        {bytes.find("tiles") + 200, "the header declares 116 chunks of pixel data, at least 3556 bytes"},
    };
    for (const auto& [keep, message] : cuts) {
        writeAll(path, bytes.substr(0, keep));
        try {
            readExr(path);
            ADD_FAILURE() << "a file cut to " << keep << " bytes was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()).rfind("cannot read '" + path + "': " + message, 0), 0u) << e.what();
        }
    }
}

// OpenEXR 3.1 reads an idmanifest attribute as 8 bytes and then size - 4 more,
// 4 past its end: the rest of the header is then read out of step (here the
// next attribute, lineOrder, comes back as "Order" and the real lineOrder
// keeps its default). kdar refuses the attribute instead of misreading it.
TEST(ExrBounds, IdManifestAttributesAreRefusedBecauseOpenExrReadsPastThem) {
    TempDir dir("kdar-exr-bounds");
    const std::string path = dir.file("manifest.exr");
    {
        Imf::Header header(2, 2);
        for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        header.lineOrder() = Imf::DECREASING_Y;
        Imf::IDManifest manifest;
        Imf::IDManifest::ChannelGroupManifest& group = manifest.add("id");
        group.setComponent("name");
        group.insert(1, "thing");
        header.insert("idManifest", Imf::IDManifestAttribute(Imf::CompressedIDManifest(manifest)));
        std::vector<float> px(4 * 3, 0.5f);
        Imf::FrameBuffer fb;
        for (const char* c : {"R", "G", "B"})
            fb.insert(c, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data()), sizeof(float), 2 * sizeof(float)));
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(2);
    }
    {
        Imf::InputFile in(path.c_str());
        EXPECT_NE(in.header().find("Order"), in.header().end()) << "OpenEXR now reads idmanifest right: kdar may too";
    }
    try {
        readExr(path);
        FAIL() << "an idmanifest attribute was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "cannot read '" + path + "': attribute 'idManifest' is an idmanifest, which "
                                         "OpenEXR 3.1 reads 4 bytes past its end");
    }
}

// A grey image — a single channel Y, or one channel of any name (R alone too), as pbrt reads
// for a float texture or a goniometric light — is read into all three of R, G
// and B; two channels that are neither R, G, B nor Y are refused.
TEST(ExrBounds, OneGreyChannelIsReadAsGrey) {
    kdar::test::TempDir dir("kdar-exr-grey");
    auto write = [&](const std::string& name, const std::vector<std::string>& channels) {
        const std::string path = dir.file(name);
        Imf::Header header(3, 2);
        for (const std::string& c : channels) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        std::vector<float> v(6 * channels.size());
        for (size_t i = 0; i < v.size(); ++i) v[i] = 0.5f + float(i);
        Imf::FrameBuffer fb;
        for (size_t c = 0; c < channels.size(); ++c)
            fb.insert(channels[c], Imf::Slice::Make(Imf::FLOAT, v.data() + c * 6, Imath::Box2i({0, 0}, {2, 1}),
                                                    sizeof(float), 3 * sizeof(float)));
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(2);
        return path;
    };
    for (const char* name : {"Y", "L", "R", "G"}) {
        const kdar::Image img = kdar::readExr(write(std::string(name) + ".exr", {name}));
        ASSERT_EQ(img.rgb.size(), 18u);
        for (int p = 0; p < 6; ++p)
            for (int c = 0; c < 3; ++c) EXPECT_EQ(img.rgb[size_t(p) * 3 + c], 0.5f + float(p)) << name;
        EXPECT_TRUE(img.aovs.empty());
    }
    const kdar::Image withAlpha = kdar::readExr(write("YA.exr", {"A", "Y"}));
    EXPECT_EQ(withAlpha.rgb[3 * 5 + 2], 0.5f + 6.0f + 5.0f) << "Y (the second written) is the grey one";
    EXPECT_EQ(withAlpha.aovs.count("A"), 1u);
    try {
        kdar::readExr(write("two.exr", {"U", "V"}));
        ADD_FAILURE() << "two channels that are not grey read as grey";
    } catch (const kdar::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no 'R' channel"), std::string::npos) << e.what();
    }
}
