// scene_gzip_test.cpp — gzip-compressed inputs (.ply.gz meshes, .pbrt.gz scenes
// and Includes) found by their magic bytes, bounded, and refused with the file
// named when corrupt or truncated; and input that is not pbrt text (binary data,
// OBJ, glTF, PLY) refused with one clear sentence instead of raw bytes.
#include <gtest/gtest.h>

#include <zlib.h>

#include <string>
#include <vector>

#include "kdar/error.h"
#include "scene/gzip_input.h"
#include "scene/input_file.h"
#include "scene/pbrt_parser.h"
#include "scene_errors.h"
#include "temp_dir.h"

using namespace kdar;
using kdar::test::expectMentions;
using kdar::test::loadError;
using kdar::test::TempDir;

namespace {

// gzip framing written by zlib itself (deflate, windowBits 16 + 15): an
// independent encoder, so the reader is not checked against its own output.
std::string gzipBytes(const std::string& plain) {
    z_stream zs{};
    EXPECT_EQ(deflateInit2(&zs, 9, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&zs, uLong(plain.size())) + 32, '\0');
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(plain.data()));
    zs.avail_in = uInt(plain.size());
    zs.next_out = reinterpret_cast<Bytef*>(out.data());
    zs.avail_out = uInt(out.size());
    EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}



// No byte of a message is a control character or DEL (binary data echoed raw).
void expectPrintable(const std::string& msg) {
    for (unsigned char c : msg) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c != 0x7F)) << "raw byte in: " << msg;
}

const std::string kPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

const std::string kWorld = "Camera \"perspective\"\nWorldBegin\n";

}  // namespace

TEST(SceneGzip, GunzipInflatesWhatZlibWrote) {
    std::string text;
    for (int i = 0; i < 5000; ++i) text += "Translate " + std::to_string(i) + " 0 0\n";
    std::string out, why;
    ASSERT_TRUE(isGzip(gzipBytes(text)));
    EXPECT_FALSE(isGzip(text));
    ASSERT_TRUE(gunzip(gzipBytes(text), 1 << 30, "the limit", out, why)) << why;
    EXPECT_EQ(out, text);
    // Concatenated members are one stream, as gzip -d reads them.
    ASSERT_TRUE(gunzip(gzipBytes("ab") + gzipBytes("cd"), 100, "the limit", out, why)) << why;
    EXPECT_EQ(out, "abcd");
}

TEST(SceneGzip, DecompressedSizeIsBoundedByTheReadersLimit) {
    // 1 MiB of zeros compresses to about 1 KiB: the limit applies to the output.
    const std::string bomb = gzipBytes(std::string(1 << 20, '0'));
    ASSERT_LT(bomb.size(), 4096u);
    std::string out, why;
    EXPECT_FALSE(gunzip(bomb, (1 << 20) - 1, "kdar's test limit", out, why));
    expectMentions(why, {"decompresses to more than kdar's test limit"});
    EXPECT_TRUE(gunzip(bomb, 1 << 20, "kdar's test limit", out, why)) << why;  // exactly at the limit
    TempDir dir;
    writeFile(dir.file("big.pbrt.gz"), bomb);
    // The file itself is within the limit; what it inflates to is not.
    EXPECT_FALSE(readInput(dir.file("big.pbrt.gz"), 4096, "the 4096-byte limit", out, why));
    expectMentions(why, {"gzip-compressed", "decompresses to more than the 4096-byte limit"});
}

TEST(SceneGzip, PlyGzMeshEqualsThePlainOne) {
    TempDir dir;
    writeFile(dir.file("quad.ply"), kPly);
    writeFile(dir.file("quad.ply.gz"), gzipBytes(kPly));
    const Scene plain = parseSceneString(kWorld + "Shape \"plymesh\" \"string filename\" \"quad.ply\"\n",
                                         dir.file("a.pbrt"));
    const Scene packed = parseSceneString(kWorld + "Shape \"plymesh\" \"string filename\" \"quad.ply.gz\"\n",
                                          dir.file("b.pbrt"));
    ASSERT_EQ(plain.shapes.size(), 1u);
    ASSERT_EQ(packed.shapes.size(), 1u);
    EXPECT_EQ(packed.shapes[0].mesh.positions, plain.shapes[0].mesh.positions);
    EXPECT_EQ(packed.shapes[0].mesh.triangles, plain.shapes[0].mesh.triangles);
    EXPECT_EQ(packed.shapes[0].mesh.triangles.size(), 2u);  // the quad, split
}

TEST(SceneGzip, SceneAndIncludeFoundByMagicBytesNotName) {
    TempDir dir;
    const std::string part = "Shape \"sphere\" \"float radius\" 2.5\n";
    writeFile(dir.file("part.pbrt.gz"), gzipBytes(part));
    writeFile(dir.file("renamed.pbrt"), gzipBytes(part));  // gzip under a plain name
    writeFile(dir.file("plain.gz"), part);                 // plain text under a .gz name
    writeFile(dir.file("main.pbrt.gz"),
              gzipBytes("Film \"rgb\" \"integer xresolution\" 33\n" + kWorld +
                        "Include \"part.pbrt.gz\"\nInclude \"renamed.pbrt\"\nImport \"plain.gz\"\n"));
    const Scene s = loadScene(dir.file("main.pbrt.gz"));
    EXPECT_EQ(s.film.width, 33);
    ASSERT_EQ(s.shapes.size(), 3u);
    for (const Shape& sh : s.shapes) EXPECT_FLOAT_EQ(sh.radius, 2.5f);
}

TEST(SceneGzip, TruncatedOrCorruptStreamsNameTheFile) {
    TempDir dir;
    std::string text;
    for (int i = 0; i < 200; ++i) text += "# comment line " + std::to_string(i * 7919) + "\n";
    const std::string gz = gzipBytes(kWorld + text);
    writeFile(dir.file("cut.pbrt.gz"), gz.substr(0, gz.size() / 2));
    expectMentions(loadError(dir.file("cut.pbrt.gz")), {dir.file("cut.pbrt.gz"), "gzip", "truncated"});
    std::string bad = gz;
    for (size_t i = 20; i < 40; ++i) bad[i] = char(bad[i] ^ 0x5A);
    writeFile(dir.file("bad.pbrt.gz"), bad);
    const std::string badMsg = loadError(dir.file("bad.pbrt.gz"));
    expectMentions(badMsg, {dir.file("bad.pbrt.gz"), "gzip", "corrupt"});
    expectPrintable(badMsg);
    // Trailing garbage after a complete stream is damage too, not silently dropped.
    writeFile(dir.file("tail.pbrt.gz"), gz + "garbage");
    expectMentions(loadError(dir.file("tail.pbrt.gz")), {"tail.pbrt.gz", "corrupt", "after the end"});
    // In an Include and a plymesh, the scene location comes first.
    writeFile(dir.file("cut.ply.gz"), gzipBytes(kPly).substr(0, 30));
    writeFile(dir.file("inc.pbrt"), kWorld + "Include \"cut.pbrt.gz\"\n");
    expectMentions(loadError(dir.file("inc.pbrt")), {"inc.pbrt:3:1", "cut.pbrt.gz", "truncated"});
    writeFile(dir.file("mesh.pbrt"), kWorld + "Shape \"plymesh\" \"string filename\" \"cut.ply.gz\"\n");
    expectMentions(loadError(dir.file("mesh.pbrt")), {"mesh.pbrt:3:", "cut.ply.gz", "truncated"});
}

TEST(SceneNotText, BinaryDataGivesAClearMessageWithoutRawBytes) {
    TempDir dir;
    writeFile(dir.file("noise.pbrt"), std::string("WorldBegin\n\x01\x02\xff\xfe\x00junk", 20));
    const std::string msg = loadError(dir.file("noise.pbrt"));
    // file:line:column first, as every scene error (the fuzz oracle's rule).
    EXPECT_EQ(msg.rfind(dir.file("noise.pbrt") + ":2:1: byte 0x01 (offset 11): binary data, not pbrt-v4 scene text", 0),
              0u) << msg;
    expectPrintable(msg);
    // Invalid UTF-8 (a lone continuation byte) is binary too; valid UTF-8 in a comment is text.
    writeFile(dir.file("latin1.pbrt"), "# caf\xe9\n" + kWorld);
    expectMentions(loadError(dir.file("latin1.pbrt")), {"latin1.pbrt:1:6: byte 0xE9 (offset 5): binary data"});
    writeFile(dir.file("utf8.pbrt"), "# caf\xc3\xa9 \xe2\x82\xac\n" + kWorld);
    EXPECT_EQ(loadError(dir.file("utf8.pbrt")), "");
    // The same through an Include, after the Include's location.
    writeFile(dir.file("main.pbrt"), kWorld + "Include \"noise.pbrt\"\n");
    const std::string inc = loadError(dir.file("main.pbrt"));
    expectMentions(inc, {"main.pbrt:3:1", "noise.pbrt", "binary data"});
    expectPrintable(inc);
    // A binary PLY header line is not echoed either.
    writeFile(dir.file("bin.ply"), std::string("\x7f" "ELF\x02\x01\x01\nrest", 12));
    writeFile(dir.file("elf.pbrt"), kWorld + "Shape \"plymesh\" \"string filename\" \"bin.ply\"\n");
    const std::string ply = loadError(dir.file("elf.pbrt"));
    expectMentions(ply, {"bin.ply:1:1", "not a PLY file", "binary data"});
    expectPrintable(ply);
}

TEST(SceneNotText, ObjGltfAndPlyGivenAsTheSceneAreNamed) {
    TempDir dir;
    writeFile(dir.file("cube.obj"), "# Blender OBJ\nmtllib cube.mtl\no Cube\nv 1 1 1\nf 1 2 3\n");
    const std::string obj = loadError(dir.file("cube.obj"));  // at its first keyword, "mtllib" on line 2
    EXPECT_EQ(obj.rfind(dir.file("cube.obj") + ":2:1: kdar reads pbrt-v4 scenes; " + dir.file("cube.obj") +
                            " looks like an OBJ file",
                        0),
              0u) << obj;
    writeFile(dir.file("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expectMentions(loadError(dir.file("tri.obj")), {"looks like an OBJ file"});
    writeFile(dir.file("scene.gltf"), "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"scenes\": []\n}\n");
    expectMentions(loadError(dir.file("scene.gltf")),
                   {dir.file("scene.gltf") + ":1:1: kdar reads pbrt-v4 scenes; " + dir.file("scene.gltf") +
                    " looks like a glTF (JSON) file"});
    writeFile(dir.file("scene.glb"), std::string("glTF\x02\x00\x00\x00", 8));
    const std::string glb = loadError(dir.file("scene.glb"));
    expectMentions(glb, {"scene.glb:1:1: kdar reads pbrt-v4 scenes;", "looks like a binary glTF (.glb) file"});
    expectPrintable(glb);
    writeFile(dir.file("mesh.ply"), kPly);
    expectMentions(loadError(dir.file("mesh.ply")), {"looks like a PLY mesh", "Shape \"plymesh\""});
    // A gzipped OBJ is recognised after inflating.
    writeFile(dir.file("cube.obj.gz"), gzipBytes("v 1 1 1\n"));
    expectMentions(loadError(dir.file("cube.obj.gz")), {"looks like an OBJ file"});
}
