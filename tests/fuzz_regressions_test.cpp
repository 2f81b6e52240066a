// fuzz_regressions_test.cpp — inputs the libFuzzer targets in fuzz/ found
// (docs/fuzzing.md), reduced to what each one needs, with the behaviour now
// promised: a kdar::Error whose message says where the input is wrong.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "film/exr_io.h"
#include "kdar/error.h"
#include "scene/pbrt_parser.h"
#include "scene/ply_reader.h"
#include "temp_dir.h"

using namespace kdar;

namespace {

// The message of the kdar::Error that parsePly throws, or "" if it succeeds.
std::string plyError(const std::string& bytes) {
    try {
        parsePly(bytes, "m.ply");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

template <typename T>
void put(std::string& out, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.append(b, sizeof(T));
}

const std::string kAsciiHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list char int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";

std::string binaryFaceHeader(const char* countType, const char* indexType) {
    return std::string("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                       "property float y\nproperty float z\nelement face 1\nproperty list ") +
           countType + " " + indexType + " vertex_indices\nend_header\n";
}

}  // namespace

// fuzz_ply found faces whose list length or indices are refused with only
// "m.ply: face 0 of 1 has 32 vertices" — no line:column, no byte — although
// docs/scene-format.md promises a position for every PLY data error.
TEST(FuzzRegressions, PlyFaceWithTooManyVerticesNamesTheLineAndColumnOfItsCount) {
    EXPECT_EQ(plyError(kAsciiHeader + "\n  32 0 1 2\n"),
              "m.ply:14:3: face 0 of 1 has 32 vertices; kdar reads triangles and quads only");
}

TEST(FuzzRegressions, PlyNegativeAsciiListLengthNamesItsPosition) {
    EXPECT_EQ(plyError(kAsciiHeader + "-3 0 1 2\n"), "m.ply:13:1: negative list length in face 0 of 1");
}

TEST(FuzzRegressions, PlyNegativeVertexIndexNamesItsPosition) {
    EXPECT_EQ(plyError(kAsciiHeader + "3 0 -1 2\n"), "m.ply:13:5: face 0 of 1 has a negative vertex index -1");
}

TEST(FuzzRegressions, PlyBinaryFaceErrorsNameTheByteOfTheOffendingValue) {
    const std::string head = binaryFaceHeader("char", "int");
    std::string wrongCount = head;
    put<std::int8_t>(wrongCount, 32);
    EXPECT_EQ(plyError(wrongCount), "m.ply: byte " + std::to_string(head.size()) +
                                        ": face 0 of 1 has 32 vertices; kdar reads triangles and quads only");
    std::string negativeCount = head;
    put<std::int8_t>(negativeCount, -1);
    EXPECT_EQ(plyError(negativeCount),
              "m.ply: byte " + std::to_string(head.size()) + ": negative list length in face 0 of 1");
    std::string negativeIndex = head;
    put<std::int8_t>(negativeIndex, 3);
    put<std::int32_t>(negativeIndex, 0);
    put<std::int32_t>(negativeIndex, -7);
    put<std::int32_t>(negativeIndex, 1);
    EXPECT_EQ(plyError(negativeIndex), "m.ply: byte " + std::to_string(head.size() + 5) +
                                           ": face 0 of 1 has a negative vertex index -7");
}

// fuzz_exr found a 412-byte file with an attribute declaring 1852727656 bytes:
// OpenEXR allocated all of it before reading (over 5 s under ASan) and then
// reported an early end of file. With a known type, as this float, OpenEXR
// instead read 4 bytes and accepted the corrupt header. kdar now checks every
// attribute's size against the file before OpenEXR sees it.
TEST(FuzzRegressions, ExrAttributeLargerThanTheFileIsRefusedBeforeOpenExrAllocatesIt) {
    test::TempDir dir;
    const std::string path = dir.file("big_attribute.exr");
    writeExr(path, Image(2, 2));
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const std::string attr = std::string("pixelAspectRatio") + '\0' + "float" + '\0';
    const std::size_t at = bytes.find(attr);
    ASSERT_NE(at, std::string::npos);
    const std::uint32_t declared = 1852727656u;
    std::memcpy(&bytes[at + attr.size()], &declared, 4);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    try {
        readExr(path);
        FAIL() << "a header attribute larger than the file was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "cannot read '" + path +
                                             "': attribute 'pixelAspectRatio' declares 1852727656 bytes, but the "
                                             "file has " + std::to_string(bytes.size()));
    }
}

// fuzz_exr (a longer run, issue 12) found files that passed that check and
// still made OpenEXR allocate up to 1.9 GB from a 132-byte file: OpenEXR reads
// a chlist until its empty name, and a float, box2i, ... as their fields,
// whatever size the attribute declares. A declared size larger than that left
// OpenEXR reading the rest of the header out of step with the file, so that
// bytes inside a value became an attribute "size" it allocated. kdar now
// requires every attribute of a type OpenEXR knows to be exactly as long as
// OpenEXR reads it. Here the padding after each value holds the attribute
// OpenEXR would have read: name "x", type "y", 1879048192 bytes.
TEST(FuzzRegressions, ExrAttributeLongerThanOpenExrReadsItIsRefused) {
    const std::string hidden = std::string("x") + '\0' + "y" + '\0' + std::string("\0\0\0\x70", 4);
    struct Case {
        std::string name, type, value, message;
    };
    std::string chlist;
    for (const char* c : {"B", "G", "R"}) {
        chlist += std::string(c) + '\0';
        put<std::int32_t>(chlist, 2);  // FLOAT
        put<std::int32_t>(chlist, 0);  // pLinear, reserved
        put<std::int32_t>(chlist, 1);
        put<std::int32_t>(chlist, 1);
    }
    chlist += '\0';
    std::string one;
    put<float>(one, 1.0f);
    const Case cases[] = {
        {"channels", "chlist", chlist + hidden,
         "attribute 'channels' has 63 bytes, but its channel list ends after 55"},
        {"pixelAspectRatio", "float", one + hidden, "attribute 'pixelAspectRatio' has 12 bytes, but OpenEXR reads a "
                                                    "float as 4"},
    };
    for (const Case& c : cases) {
        test::TempDir dir;
        const std::string path = dir.file("desync.exr");
        writeExr(path, Image(2, 2));
        std::string bytes = test::readBytes(path);
        // Replace the attribute's value (and size) with the padded one.
        const std::string key = c.name + '\0' + c.type + '\0';
        const std::size_t at = bytes.find(key);
        ASSERT_NE(at, std::string::npos) << c.name;
        std::int32_t size = 0;
        std::memcpy(&size, &bytes[at + key.size()], 4);
        std::string attr = key;
        put<std::int32_t>(attr, std::int32_t(c.value.size()));
        attr += c.value;
        bytes.replace(at, key.size() + 4 + std::size_t(size), attr);
        std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
        try {
            readExr(path);
            FAIL() << c.name << ": a value longer than OpenEXR reads was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), "cannot read '" + path + "': " + c.message);
        }
    }
}

// fuzz_exr found a data window from (-2^31, -2^31) to (2^31 - 1, 2^31 - 1):
// the header walk multiplied its sides (2^32 each) in int64, which overflows
// (UBSan: "signed integer overflow"); the product wrapped to 0 and the window
// passed the bound. The sides are now compared with the bound by division.
TEST(FuzzRegressions, ExrDataWindowWhoseAreaOverflowsIsRefused) {
    test::TempDir dir;
    const std::string path = dir.file("huge_window.exr");
    writeExr(path, Image(2, 2));
    std::string bytes = test::readBytes(path);
    const std::string key = std::string("dataWindow") + '\0' + "box2i" + '\0';
    const std::size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    const std::int32_t box[4] = {INT32_MIN, INT32_MIN, INT32_MAX, INT32_MAX};
    std::memcpy(&bytes[at + key.size() + 4], box, sizeof box);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    try {
        readExr(path);
        FAIL() << "a data window of 2^64 pixels was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "cannot read '" + path + "': unsupported data window 4294967296x4294967296");
    }
}

// fuzz_pbrt found Include "inc.pbrt<NUL>...": open() stopped at the NUL and
// read inc.pbrt, and errors inside it were then named "inc.pbrt<NUL>...:3:1",
// a file that does not exist, cut short on any terminal. A file name with a
// NUL byte is refused, for Include and for plymesh alike: since scene text is
// checked to be text before lexing (scene_sniff.h), at the NUL's byte offset
// (Context::resolve keeps its own check for names that do not come from text).
TEST(FuzzRegressions, FileNamesWithANulByteAreRefusedAtTheName) {
    test::TempDir dir;
    std::ofstream(dir.file("inc.pbrt")) << "WorldBegin\n";
    const std::string scene = dir.file("s.pbrt");
    for (const std::string& text : {std::string("Include \"inc.pbrt") + '\0' + "x\"\n",
                                    std::string("WorldBegin\nShape \"plymesh\" \"string filename\" \"m.ply") +
                                        '\0' + "\"\n"}) {
        try {
            parseSceneString(text, scene);
            FAIL() << "a file name with a NUL byte was accepted";
        } catch (const Error& e) {
            const std::string m = e.what();
            EXPECT_EQ(m.find('\0'), std::string::npos) << "the message carries the NUL";
            const size_t nul = text.find('\0');
            EXPECT_NE(m.find("byte 0x00 (offset " + std::to_string(nul) + "): binary data"), std::string::npos) << m;
            EXPECT_EQ(m.rfind(scene + ":", 0), 0u) << m;
        }
    }
}
