// ply_reader_test.cpp — PLY ASCII and binary (little- and big-endian) round trips (files
// written here into a temp dir), plymesh in a scene, and malformed files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <unistd.h>

#include "kdar/error.h"
#include "scene/pbrt_parser.h"
#include "scene/ply_reader.h"

using namespace kdar;

namespace {

class PlyTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir = std::filesystem::temp_directory_path() /
              ("kdar_ply_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
    }
    void TearDown() override { std::filesystem::remove_all(dir); }
    std::string write(const std::string& name, const std::string& bytes) {
        auto p = dir / name;
        std::ofstream(p, std::ios::binary) << bytes;
        return p.string();
    }
    std::filesystem::path dir;
};

// Big-endian files are written by reversing each value's bytes here, so the
// reader's byte order is checked against an independent writer.
bool gBigEndian = false;

template <typename T>
void put(std::string& out, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (gBigEndian) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
}

const std::vector<glm::vec3> kCube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.25f, -1.75f}};

std::string asciiPly() {
    return "ply\nformat ascii 1.0\ncomment written by the test\n"
           "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty uchar red\n"
           "element face 2\nproperty list uchar int vertex_indices\nproperty int flags\n"
           "end_header\n"
           "0 0 0 0 255\n1 0 0 0 1\n1 1 0 0 2\n0 1 0 0 3\n0.5 0.25 -1.75 0 4\n"
           "4 0 1 2 3 7\n3 0 1 4 9\n";
}

// double coordinates, an extra element with a list before the faces, uint indices.
std::string binaryPly(size_t dropBytes = 0, float nanAt = 0.0f, bool bigEndian = false) {
    gBigEndian = bigEndian;
    std::string h = std::string("ply\r\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\r\n"
                    "element vertex 5\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
                    "element extra 1\r\nproperty list int short stuff\r\n"
                    "element face 2\r\nproperty list uchar uint vertex_indices\r\n"
                    "end_header\r\n";
    std::string d;
    for (size_t i = 0; i < kCube.size(); ++i)
        for (int a = 0; a < 3; ++a) put<double>(d, (i == 2 && a == 1 && nanAt != 0.0f) ? double(nanAt) : kCube[i][a]);
    put<int32_t>(d, 2);
    put<int16_t>(d, 7);
    put<int16_t>(d, 8);
    put<uint8_t>(d, 4);
    for (uint32_t v : {0u, 1u, 2u, 3u}) put<uint32_t>(d, v);
    put<uint8_t>(d, 3);
    for (uint32_t v : {0u, 1u, 4u}) put<uint32_t>(d, v);
    d.resize(d.size() - dropBytes);
    gBigEndian = false;
    return h + d;
}

void expectMesh(const PlyMesh& m) {
    ASSERT_EQ(m.positions.size(), kCube.size());
    for (size_t i = 0; i < kCube.size(); ++i) EXPECT_EQ(m.positions[i], kCube[i]) << "vertex " << i;
    ASSERT_EQ(m.triangles.size(), 3u);
    EXPECT_EQ(m.triangles[0], glm::uvec3(0, 1, 2));  // the quad, split 0 1 2 / 0 2 3
    EXPECT_EQ(m.triangles[1], glm::uvec3(0, 2, 3));
    EXPECT_EQ(m.triangles[2], glm::uvec3(0, 1, 4));
    EXPECT_EQ(m.quadCount, 1u);
}

void expectThrowsWith(const std::function<void()>& f, const std::vector<std::string>& needles) {
    try {
        f();
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        std::string msg = e.what();
        for (const std::string& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
    }
}

}  // namespace

TEST_F(PlyTest, AsciiRoundTrip) { expectMesh(readPly(write("a.ply", asciiPly()))); }

TEST_F(PlyTest, BinaryLittleEndianRoundTrip) { expectMesh(readPly(write("b.ply", binaryPly()))); }

TEST_F(PlyTest, BinaryBigEndianRoundTrip) {
    const std::string big = binaryPly(0, 0.0f, true);
    // The data really differs from the little-endian file's (not the same bytes relabelled).
    const std::string little = binaryPly();
    ASSERT_EQ(big.size() + 3, little.size());  // "big" vs "little" in the header
    EXPECT_NE(big.substr(big.size() - 40), little.substr(little.size() - 40));
    const PlyMesh b = readPly(write("be.ply", big));
    expectMesh(b);
    const PlyMesh l = readPly(write("le.ply", little));
    const PlyMesh a = readPly(write("a.ply", asciiPly()));
    EXPECT_EQ(b.positions, l.positions);
    EXPECT_EQ(b.positions, a.positions);
    EXPECT_EQ(b.triangles, l.triangles);
    EXPECT_EQ(b.triangles, a.triangles);
    // Truncated big-endian data names the byte where it ends, like little-endian.
    expectThrowsWith([&] { readPly(write("cut.ply", binaryPly(2, 0.0f, true))); },
                     {"cut.ply: byte", "truncated data", "face 1 of 2"});
    // A NaN written big-endian is read as one (checked where the scene uses the mesh).
    std::ofstream(dir / "nan.ply", std::ios::binary) << binaryPly(0, std::numeric_limits<float>::quiet_NaN(), true);
    expectThrowsWith([&] { parseSceneString("WorldBegin\nShape \"plymesh\" \"string filename\" \"nan.ply\"\n",
                                            (dir / "s.pbrt").string()); },
                     {"nan.ply", "vertex 2"});
}

TEST_F(PlyTest, PlymeshInASceneResolvesRelativeToTheScene) {
    write("b.ply", binaryPly());
    std::filesystem::create_directories(dir / "meshes");
    std::ofstream(dir / "meshes" / "a.ply", std::ios::binary) << asciiPly();
    std::ofstream(dir / "s.pbrt") << "WorldBegin\nTranslate 0 0 10\nShape \"plymesh\" \"string filename\" \"b.ply\"\n"
                                     "Shape \"plymesh\" \"string filename\" \"meshes/a.ply\"\n"
                                     "LightSource \"point\"\n";
    Scene s = loadScene((dir / "s.pbrt").string());
    ASSERT_EQ(s.shapes.size(), 2u);
    EXPECT_EQ(s.shapes[0].mesh.triangles.size(), 3u);
    EXPECT_EQ(s.shapes[1].mesh.positions.size(), 5u);
    glm::vec3 p = glm::vec3(s.shapes[0].objectToWorld.start * glm::vec4(s.shapes[0].mesh.positions[4], 1.0f));
    EXPECT_FLOAT_EQ(p.z, 10.0f - 1.75f);
    EXPECT_EQ(s.shapes[0].where, (dir / "s.pbrt").string() + ":3");
    EXPECT_TRUE(s.approximations.empty());  // splitting quads is exact
}

TEST_F(PlyTest, BadHeader) {
    expectThrowsWith([&] { readPly(write("x.ply", "plx\nformat ascii 1.0\nend_header\n")); },
                     {"x.ply:1:1:", "not a PLY file", "plx"});
    expectThrowsWith([&] { readPly(write("x.ply", "ply\nformat ascii 1.0\nelemnt vertex 3\nend_header\n")); },
                     {"x.ply:3:1:", "'elemnt'"});
    expectThrowsWith([&] { readPly(write("x.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n")); },
                     {"x.ply:2:", "unknown PLY format 'binary_middle_endian'"});
    expectThrowsWith([&] { readPly(write("x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n")); },
                     {"x.ply:", "end_header"});
    expectThrowsWith([&] {
        readPly(write("x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flt x\nend_header\n"));
    }, {"x.ply:4:", "'flt'"});
    expectThrowsWith([&] { readPly(write("x.ply", "")); }, {"x.ply", "empty"});
}

TEST_F(PlyTest, TruncatedAndMalformedData) {
    std::string ascii = asciiPly();
    ascii.resize(ascii.find("0.5 0.25"));  // drop the last vertex and the faces
    expectThrowsWith([&] { readPly(write("t.ply", ascii)); }, {"t.ply:", "truncated", "vertex 4"});
    expectThrowsWith([&] { readPly(write("t.ply", binaryPly(5))); }, {"t.ply: byte", "truncated", "face 1"});
    std::string word = asciiPly();
    word.replace(word.find("1 1 0 0 2"), 1, "abc");
    expectThrowsWith([&] { readPly(write("w.ply", word)); }, {"w.ply:16:1:", "'abc'", "vertex 2"});
    std::string penta = asciiPly();
    penta.replace(penta.find("3 0 1 4 9"), 9, "5 0 1 2 3 4 9");
    expectThrowsWith([&] { readPly(write("p.ply", penta)); }, {"p.ply", "face 1", "5 vertices"});
}

TEST_F(PlyTest, UnreadableFileThroughAScene) {
    std::filesystem::create_directories(dir / "d.ply");  // a directory is not a readable PLY
    expectThrowsWith([&] {
        parseSceneString("WorldBegin\nShape \"plymesh\" \"string filename\" \"d.ply\"\n", (dir / "s.pbrt").string());
    }, {"s.pbrt:2:17:", "d.ply"});
    expectThrowsWith([&] {
        parseSceneString("WorldBegin\nShape \"plymesh\" \"string filename\" \"none.ply\"\n", (dir / "s.pbrt").string());
    }, {"s.pbrt:2:17:", "none.ply", "cannot open"});
}

TEST_F(PlyTest, SceneRejectsNanVerticesAndOutOfRangeIndices) {
    write("nan.ply", binaryPly(0, std::numeric_limits<float>::quiet_NaN()));
    expectThrowsWith([&] {
        parseSceneString("WorldBegin\nShape \"plymesh\" \"string filename\" \"nan.ply\"\n", (dir / "s.pbrt").string());
    }, {"s.pbrt:2:17:", "nan.ply", "vertex 2", "non-finite"});
    std::string bad = asciiPly();
    bad.replace(bad.find("3 0 1 4 9"), 9, "3 0 1 5 9");
    write("range.ply", bad);
    expectThrowsWith([&] {
        parseSceneString("WorldBegin\nShape \"plymesh\" \"string filename\" \"range.ply\"\n", (dir / "s.pbrt").string());
    }, {"s.pbrt:2:17:", "range.ply", "vertex 5", "out of range"});
}

// Issue 12: an element with entries but no properties has no data that could
// run out, so its count alone drove the read loop (10^18 never ended). It is
// refused from the header; a small count shows it here without the hang
// (cli_hostile_test runs the 10^18 case under a time limit).
TEST_F(PlyTest, AnElementWithEntriesButNoPropertiesIsRefusedAtItsLine) {
    std::string ply = asciiPly();
    ply.replace(ply.find("element face"), 0, "element junk 1000\n");
    expectThrowsWith([&] { parsePly(ply, "j.ply"); }, {"j.ply:10:1:", "element 'junk'", "1000", "no properties"});
    std::string empty = asciiPly();
    empty.replace(empty.find("element face"), 0, "element junk 0\n");  // no entries: nothing to refuse
    expectMesh(parsePly(empty, "e.ply"));
}

// A declared count far beyond the data is reported where the data ends, and
// reserves no memory for the count (2^50 vertices would need 12 PiB).
TEST_F(PlyTest, AHugeDeclaredCountIsReportedWhereTheDataEndsWithoutAllocatingForIt) {
    std::string ply = binaryPly();
    ply.replace(ply.find("element vertex 5"), 16, "element vertex 1125899906842624");
    expectThrowsWith([&] { parsePly(ply, "h.ply"); }, {"h.ply: byte", "truncated", "the file ends in vertex 6 of 1125899906842624"});
}

// Texture coordinates under pbrt-v4's names (u v, s t, texture_u texture_v,
// texture_s texture_t), interleaved with other properties; none: empty.
TEST_F(PlyTest, TextureCoordinatesAreReadUnderEveryPbrtName) {
    for (const std::pair<const char*, const char*>& names :
         {std::pair{"u", "v"}, std::pair{"s", "t"}, std::pair{"texture_u", "texture_v"},
          std::pair{"texture_s", "texture_t"}}) {
        const std::string ply = std::string("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n") +
                                "property float " + names.first + "\nproperty float y\nproperty float z\n" +
                                "property float " + names.second +
                                "\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                "0 0.25 0 0 0.5\n1 0.75 0 0 0.125\n0 1 1 0 2\n3 0 1 2\n";
        const PlyMesh m = parsePly(ply, "uv.ply");
        ASSERT_EQ(m.uv.size(), 3u) << names.first;
        EXPECT_EQ(m.uv[0], glm::vec2(0.25f, 0.5f)) << names.first;
        EXPECT_EQ(m.uv[1], glm::vec2(0.75f, 0.125f)) << names.first;
        EXPECT_EQ(m.uv[2], glm::vec2(1.0f, 2.0f)) << names.first;
        EXPECT_EQ(m.positions[1], glm::vec3(1.0f, 0.0f, 0.0f));
    }
    EXPECT_TRUE(parsePly(asciiPly(), "a.ply").uv.empty());
    // Only u without v is no pair: no texture coordinates.
    const std::string half = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nproperty float u\nelement face 1\nproperty list uchar int "
                             "vertex_indices\nend_header\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n";
    EXPECT_TRUE(parsePly(half, "h.ply").uv.empty());
}
