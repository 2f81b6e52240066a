// fuzz_ply.cpp — libFuzzer target: the PLY reader from bytes (parsePly, the
// in-memory half of readPly; no file is involved).
//
// The oracle: parsePly returns a mesh, or throws kdar::Error whose message
// begins "fuzz.ply:LINE:COLUMN: " (header and ASCII data) or
// "fuzz.ply: byte N: " (binary data), as docs/scene-format.md promises, or is
// the empty-file error. The mesh's sizes are checked against the input (a
// reader that invents data is as wrong as one that crashes).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_support.h"
#include "kdar/error.h"
#include "scene/ply_reader.h"

namespace {

const char kName[] = "fuzz.ply";

void checkMessage(const std::string& m) {
    const char* rule = "a PLY error begins fuzz.ply:LINE:COLUMN: or fuzz.ply: byte N: (docs/scene-format.md)";
    const std::string prefix = std::string(kName) + ":";
    kdar::fuzz::requirePrefix(m, prefix, rule);
    const std::string rest = m.substr(prefix.size());
    if (kdar::fuzz::startsWithLineColumn(rest)) return;
    if (rest == " empty file, not a PLY file") return;
    if (rest.compare(0, 6, " byte ") == 0) {
        size_t i = 6, digits = 0;
        while (i < rest.size() && rest[i] >= '0' && rest[i] <= '9') ++i, ++digits;
        if (digits > 0 && rest.compare(i, 2, ": ") == 0) return;
    }
    kdar::fuzz::reject(m, rule);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    try {
        const kdar::PlyMesh mesh = kdar::parsePly(bytes, kName);
        // Every vertex takes at least one byte of data, every triangle likewise.
        if (mesh.positions.size() > size || mesh.triangles.size() > size) {
            std::fprintf(stderr, "kdar fuzz: %zu bytes gave %zu vertices and %zu triangles\n", size,
                         mesh.positions.size(), mesh.triangles.size());
            std::abort();
        }
    } catch (const kdar::Error& e) {
        checkMessage(e.what());
    }
    return 0;
}
