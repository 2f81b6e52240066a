// fuzz_pbrt.cpp — libFuzzer target: the pbrt scene parser from text.
//
// Every input is parsed with parseSceneString, named <privateDir>/fuzz.pbrt so
// that Include and plymesh resolve into the private directory, where a few
// fixture files wait (an include and two tiny PLY meshes, ASCII and binary).
// Inputs containing '/' are skipped: no absolute or nested path can reach the
// real filesystem (a name without '/' is always a file of the private
// directory, or the directory itself, which the parser refuses).
//
// The oracle: the parser returns a Scene, or throws kdar::Error whose message
// names the file and line:column (or is the one whole-file error, a missing
// WorldBegin). Anything else — another exception, a crash, ASan/UBSan report,
// a hang or an allocation beyond libFuzzer's limit — is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "kdar/error.h"
#include "scene/pbrt_parser.h"

namespace {

// The fixtures the dictionary names (fuzz/pbrt.dict).
const char kInclude[] =
    "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
    "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 2]\n";
const char kAsciiPly[] =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

std::string binaryPly() {
    std::string s =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    s += char(3);
    const std::uint32_t idx[3] = {0, 1, 2};
    s.append(reinterpret_cast<const char*>(idx), sizeof idx);
    return s;
}

// The files an error may name: the scene (never written: its text is in
// memory) and the fixtures, which an input may Include whatever they hold.
const char* const kFiles[] = {"fuzz.pbrt", "inc.pbrt", "mesh.ply", "bin.ply"};
std::string g_scene;  // <privateDir>/fuzz.pbrt

void checkMessage(const std::string& m) {
    const char* rule = "a scene error begins FILE:LINE:COLUMN: (docs/scene-format.md, Errors)";
    for (const char* file : kFiles) {
        const std::string prefix = kdar::fuzz::privateDir() + "/" + file + ":";
        if (m.compare(0, prefix.size(), prefix) != 0) continue;
        const std::string rest = m.substr(prefix.size());
        if (kdar::fuzz::startsWithLineColumn(rest) || rest == " the scene has no WorldBegin") return;
        kdar::fuzz::reject(m, rule);
    }
    kdar::fuzz::reject(m, rule);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    const std::string& dir = kdar::fuzz::privateDir();
    g_scene = dir + "/fuzz.pbrt";
    kdar::fuzz::writeFile(dir + "/inc.pbrt", kInclude);
    kdar::fuzz::writeFile(dir + "/mesh.ply", kAsciiPly);
    kdar::fuzz::writeFile(dir + "/bin.ply", binaryPly());
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    if (text.find('/') != std::string::npos) return -1;  // -1: not added to the corpus
    try {
        kdar::parseSceneString(text, g_scene);
    } catch (const kdar::Error& e) {
        checkMessage(e.what());
    }
    return 0;
}
