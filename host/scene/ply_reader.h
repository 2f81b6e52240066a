// ply_reader.h — a small PLY reader for pbrt's "plymesh" shape (Debian 12 ships
// no PLY library).
//
// Reads ASCII, binary_little_endian and binary_big_endian files: vertex x y z (float or double),
// texture coordinates (u v, s t, texture_u texture_v or texture_s texture_t, as pbrt-v4) and
// face vertex_indices (or vertex_index) lists of any integer type with 3 or 4
// entries; quads are split into two triangles (0 1 2, 0 2 3). Other elements and
// properties are skipped. Errors are kdar::Error naming the file and, for the
// header and ASCII data, line:column and the offending word; for binary data the
// byte offset.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kdar {

struct PlyMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::uvec3> triangles;  // indices as stored (range is NOT checked here)
    std::vector<glm::vec2> uv;          // per vertex, or empty (no texture coordinates in the file)
    std::vector<glm::vec3> normals;     // per vertex (nx ny nz), or empty (none in the file)
    size_t quadCount = 0;               // faces that were split
};

// `shownPath` is how the file is named in messages (defaults to `path`).
PlyMesh readPly(const std::string& path, const std::string& shownPath = "");

// The same from bytes already in memory (tests, and readPly itself).
PlyMesh parsePly(const std::string& bytes, const std::string& shownPath);

}  // namespace kdar
