// ply_reader.cpp — PLY header parsing and ASCII / binary (little- and big-endian) data reading.
#include "scene/ply_reader.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cctype>
#include <cstring>
#include <sstream>

#include "kdar/error.h"
#include "scene/input_file.h"
#include "scene/scene_sniff.h"

namespace kdar {

namespace {

// Binary values are copied as they are (little-endian files) or byte-reversed
// (big-endian files); both assume a little-endian host.
static_assert(std::endian::native == std::endian::little, "the binary PLY reader assumes a little-endian host");

enum class Encoding { Ascii, LittleEndian, BigEndian };

enum class PType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parseType(const std::string& s, PType& t) {
    struct Entry {
        const char* a;
        const char* b;
        PType t;
    };
    static const Entry table[] = {
        {"char", "int8", PType::Int8},      {"uchar", "uint8", PType::UInt8},
        {"short", "int16", PType::Int16},   {"ushort", "uint16", PType::UInt16},
        {"int", "int32", PType::Int32},     {"uint", "uint32", PType::UInt32},
        {"float", "float32", PType::Float32}, {"double", "float64", PType::Float64},
    };
    for (const Entry& e : table)
        if (s == e.a || s == e.b) {
            t = e.t;
            return true;
        }
    return false;
}

size_t typeSize(PType t) {
    switch (t) {
        case PType::Int8: case PType::UInt8: return 1;
        case PType::Int16: case PType::UInt16: return 2;
        case PType::Int32: case PType::UInt32: case PType::Float32: return 4;
        case PType::Float64: return 8;
    }
    return 1;
}

bool isFloatType(PType t) { return t == PType::Float32 || t == PType::Float64; }

struct Property {
    std::string name;
    bool isList = false;
    PType countType = PType::UInt8;
    PType valueType = PType::Float32;
};

struct Element {
    std::string name;
    size_t count = 0;
    std::vector<Property> props;
    int line = 0;
};

// Reads values one at a time from either encoding, with positions for messages.
class DataReader {
public:
    DataReader(const std::string& bytes, size_t pos, Encoding enc, int line, const std::string& file)
        : b_(bytes), pos_(pos), ascii_(enc == Encoding::Ascii), bigEndian_(enc == Encoding::BigEndian), line_(line),
          file_(file) {}

    // `what` describes the value for messages, e.g. "vertex 3".
    double read(PType t, const std::string& what) {
        return ascii_ ? readAscii(t, what) : readBinary(t, what);
    }

    // For a value that was read but is not allowed (a face of 5 vertices, a
    // negative index): names where that value is, as every PLY data error does.
    [[noreturn]] void failAtLastValue(const std::string& msg) const {
        if (ascii_) throw Error(file_ + ":" + std::to_string(tokLine_) + ":" + std::to_string(tokCol_) + ": " + msg);
        throw Error(file_ + ": byte " + std::to_string(lastStart_) + ": " + msg);
    }

private:
    [[noreturn]] void failHere(const std::string& msg) const {
        if (ascii_) throw Error(file_ + ":" + std::to_string(tokLine_) + ":" + std::to_string(tokCol_) + ": " + msg);
        throw Error(file_ + ": byte " + std::to_string(pos_) + ": " + msg);
    }

    double readAscii(PType t, const std::string& what) {
        while (pos_ < b_.size() && std::isspace((unsigned char)b_[pos_])) {
            if (b_[pos_] == '\n') {
                ++line_;
                lineStart_ = pos_ + 1;
            }
            ++pos_;
        }
        tokLine_ = line_;
        tokCol_ = int(pos_ - lineStart_) + 1;
        if (pos_ >= b_.size()) failHere("truncated data: the file ends in " + what);
        size_t start = pos_;
        while (pos_ < b_.size() && !std::isspace((unsigned char)b_[pos_])) ++pos_;
        std::string word = b_.substr(start, pos_ - start);
        char* end = nullptr;
        errno = 0;
        if (isFloatType(t)) {
            double v = std::strtod(word.c_str(), &end);
            if (end != word.c_str() + word.size()) failHere("expected a number in " + what + ", got '" + word + "'");
            return v;
        }
        long long v = std::strtoll(word.c_str(), &end, 10);
        if (end != word.c_str() + word.size() || errno == ERANGE)
            failHere("expected an integer in " + what + ", got '" + word + "'");
        return double(v);
    }

    double readBinary(PType t, const std::string& what) {
        size_t n = typeSize(t);
        if (pos_ + n > b_.size())
            failHere("truncated data: the file ends in " + what + " (" + std::to_string(b_.size()) + " bytes)");
        char raw[8];
        std::memcpy(raw, b_.data() + pos_, n);
        if (bigEndian_) std::reverse(raw, raw + n);
        const char* p = raw;
        lastStart_ = pos_;
        pos_ += n;
        switch (t) {
            case PType::Int8: { int8_t v; std::memcpy(&v, p, 1); return v; }
            case PType::UInt8: { uint8_t v; std::memcpy(&v, p, 1); return v; }
            case PType::Int16: { int16_t v; std::memcpy(&v, p, 2); return v; }
            case PType::UInt16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
            case PType::Int32: { int32_t v; std::memcpy(&v, p, 4); return v; }
            case PType::UInt32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
            case PType::Float32: { float v; std::memcpy(&v, p, 4); return v; }
            case PType::Float64: { double v; std::memcpy(&v, p, 8); return v; }
        }
        return 0.0;
    }

    const std::string& b_;
    size_t pos_;
    bool ascii_;
    bool bigEndian_;
    int line_;
    size_t lineStart_ = 0;
    int tokLine_ = 0, tokCol_ = 0;  // of the last ASCII value
    size_t lastStart_ = 0;          // first byte of the last binary value
    const std::string& file_;

public:
    void setLineStart(size_t s) { lineStart_ = s; }
};

// The fewest bytes one entry of `e` can take: binary, each scalar's size and
// each list's count; ASCII, two characters (a digit and a separator) per value.
// Lists may be empty, except the face's index list (`indexProp`) which kdar
// reads only with 3 or 4 entries.
size_t minEntryBytes(const Element& e, bool ascii, int indexProp) {
    size_t n = 0;
    for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        size_t listMin = int(k) == indexProp ? 3 : 0;
        if (ascii) n += 2 * (p.isList ? 1 + listMin : 1);
        else n += p.isList ? typeSize(p.countType) + listMin * typeSize(p.valueType) : typeSize(p.valueType);
    }
    return n;
}

}  // namespace

PlyMesh parsePly(const std::string& bytes, const std::string& file) {
    auto failAt = [&](int line, int col, const std::string& msg) -> void {
        throw Error(file + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + msg);
    };
    // --- header ---
    size_t pos = 0;
    int line = 0;
    bool ascii = false, sawFormat = false, sawEnd = false;
    Encoding encoding = Encoding::LittleEndian;
    std::vector<Element> elements;
    while (pos < bytes.size() && !sawEnd) {
        size_t eol = bytes.find('\n', pos);
        if (eol == std::string::npos) eol = bytes.size();
        std::string text = bytes.substr(pos, eol - pos);
        if (!text.empty() && text.back() == '\r') text.pop_back();
        pos = eol < bytes.size() ? eol + 1 : eol;
        ++line;
        std::istringstream in(text);
        std::string key;
        in >> key;
        if (line == 1) {
            if (firstBinaryByte(text) != std::string::npos)  // never echo binary bytes to a terminal
                failAt(1, 1, "not a PLY file: it starts with binary data, not the line 'ply'");
            if (key != "ply" || text.find_first_not_of(" \t", 3) != std::string::npos)
                failAt(1, 1, "not a PLY file: the first line must be 'ply', got '" + text.substr(0, 40) + "'");
            continue;
        }
        if (key.empty() || key == "comment" || key == "obj_info") continue;
        if (key == "format") {
            std::string fmt, version;
            in >> fmt >> version;
            if (fmt == "ascii") encoding = Encoding::Ascii;
            else if (fmt == "binary_little_endian") encoding = Encoding::LittleEndian;
            else if (fmt == "binary_big_endian") encoding = Encoding::BigEndian;
            else failAt(line, 8, "unknown PLY format '" + fmt + "'");
            ascii = encoding == Encoding::Ascii;
            if (version != "1.0") failAt(line, 1, "unsupported PLY version '" + version + "'");
            sawFormat = true;
        } else if (key == "element") {
            Element e;
            std::string count;
            in >> e.name >> count;
            char* end = nullptr;
            long long n = std::strtoll(count.c_str(), &end, 10);
            if (e.name.empty() || count.empty() || *end != '\0' || n < 0)
                failAt(line, 1, "malformed element line '" + text + "' (expected: element NAME COUNT)");
            e.count = size_t(n);
            e.line = line;
            elements.push_back(e);
        } else if (key == "property") {
            if (elements.empty()) failAt(line, 1, "property before any element: '" + text + "'");
            Property p;
            std::string t1;
            in >> t1;
            if (t1 == "list") {
                std::string ct, vt;
                in >> ct >> vt >> p.name;
                p.isList = true;
                if (!parseType(ct, p.countType) || isFloatType(p.countType))
                    failAt(line, 1, "bad list count type '" + ct + "' in '" + text + "'");
                if (!parseType(vt, p.valueType)) failAt(line, 1, "unknown property type '" + vt + "' in '" + text + "'");
            } else {
                in >> p.name;
                if (!parseType(t1, p.valueType)) failAt(line, 1, "unknown property type '" + t1 + "' in '" + text + "'");
            }
            if (p.name.empty()) failAt(line, 1, "property without a name: '" + text + "'");
            elements.back().props.push_back(p);
        } else if (key == "end_header") {
            sawEnd = true;
        } else {
            failAt(line, 1, "unknown PLY header keyword '" + key + "'");
        }
    }
    if (line == 0) throw Error(file + ": empty file, not a PLY file");
    if (!sawEnd) failAt(line, 1, "PLY header has no 'end_header'");
    if (!sawFormat) failAt(line, 1, "PLY header has no 'format' line");

    // --- which element/property carries what ---
    const Element* vertexEl = nullptr;
    const Element* faceEl = nullptr;
    for (const Element& e : elements) {
        if (e.name == "vertex") vertexEl = &e;
        if (e.name == "face") faceEl = &e;
    }
    if (!vertexEl) failAt(line, 1, "PLY file has no 'vertex' element");
    if (!faceEl) failAt(line, 1, "PLY file has no 'face' element (kdar reads triangle and quad meshes)");
    int xyz[3] = {-1, -1, -1};
    for (size_t i = 0; i < vertexEl->props.size(); ++i) {
        const Property& p = vertexEl->props[i];
        for (int a = 0; a < 3; ++a)
            if (p.name == std::string(1, char('x' + a))) {
                if (p.isList) failAt(vertexEl->line, 1, "vertex property '" + p.name + "' must not be a list");
                xyz[a] = int(i);
            }
    }
    for (int a = 0; a < 3; ++a)
        if (xyz[a] < 0)
            failAt(vertexEl->line, 1, std::string("vertex element has no '") + char('x' + a) + "' property");
    // Shading normals: nx, ny and nz, all three or none (pbrt-v4 reads them so).
    int nProp[3] = {-1, -1, -1};
    for (size_t i = 0; i < vertexEl->props.size(); ++i)
        for (int a = 0; a < 3; ++a)
            if (vertexEl->props[i].name == std::string("n") + char('x' + a) && !vertexEl->props[i].isList)
                nProp[a] = int(i);
    const bool hasNormals = nProp[0] >= 0 && nProp[1] >= 0 && nProp[2] >= 0;
    // Texture coordinates under any of pbrt-v4's names (the first pair present).
    int uvProp[2] = {-1, -1};
    static const char* const kUvNames[4][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"},
                                               {"texture_s", "texture_t"}};
    for (const auto& pair : kUvNames) {
        int found[2] = {-1, -1};
        for (size_t i = 0; i < vertexEl->props.size(); ++i)
            for (int a = 0; a < 2; ++a)
                if (vertexEl->props[i].name == pair[a] && !vertexEl->props[i].isList) found[a] = int(i);
        if (found[0] >= 0 && found[1] >= 0) {
            uvProp[0] = found[0];
            uvProp[1] = found[1];
            break;
        }
    }
    int indexProp = -1;
    for (size_t i = 0; i < faceEl->props.size(); ++i)
        if (faceEl->props[i].name == "vertex_indices" || faceEl->props[i].name == "vertex_index") indexProp = int(i);
    if (indexProp < 0) failAt(faceEl->line, 1, "face element has no 'vertex_indices' list");
    if (!faceEl->props[indexProp].isList || isFloatType(faceEl->props[indexProp].valueType))
        failAt(faceEl->line, 1, "face 'vertex_indices' must be a list of integers");

    // An element without properties has no data to run out of: its count alone
    // would drive the read loop (a hostile 10^18 never ends), so it is refused.
    for (const Element& e : elements)
        if (e.count > 0 && e.props.empty())
            failAt(e.line, 1, "element '" + e.name + "' declares " + std::to_string(e.count) +
                                  " entries but no properties (entries without data)");
    const size_t dataBytes = bytes.size() - pos;

    // --- data ---
    DataReader in(bytes, pos, encoding, line + 1, file);
    in.setLineStart(pos);
    PlyMesh mesh;
    for (const Element& e : elements) {
        bool isVertex = &e == vertexEl, isFace = &e == faceEl;
        // Reserve no more than the data can hold: a count beyond it is reported
        // where the data ends, but must not allocate memory first.
        if (isVertex || isFace) {  // both have properties (checked above), so entries take bytes
            size_t fits = dataBytes / minEntryBytes(e, ascii, isFace ? indexProp : -1) + 1;
            if (isVertex) {
                mesh.positions.reserve(std::min(e.count, fits));
                if (uvProp[0] >= 0) mesh.uv.reserve(std::min(e.count, fits));
                if (hasNormals) mesh.normals.reserve(std::min(e.count, fits));
            } else {
                mesh.triangles.reserve(std::min(e.count, fits));
            }
        }
        for (size_t i = 0; i < e.count; ++i) {
            std::string what = e.name + " " + std::to_string(i) + " of " + std::to_string(e.count);
            glm::vec3 p(0.0f);
            glm::vec2 uv(0.0f);
            glm::vec3 n(0.0f);
            for (size_t k = 0; k < e.props.size(); ++k) {
                const Property& pr = e.props[k];
                if (!pr.isList) {
                    double v = in.read(pr.valueType, what);
                    if (isVertex) {
                        for (int a = 0; a < 3; ++a)
                            if (int(k) == xyz[a]) p[a] = float(v);
                        for (int a = 0; a < 2; ++a)
                            if (int(k) == uvProp[a]) uv[a] = float(v);
                        for (int a = 0; a < 3; ++a)
                            if (hasNormals && int(k) == nProp[a]) n[a] = float(v);
                    }
                    continue;
                }
                double nd = in.read(pr.countType, what);
                if (nd < 0) in.failAtLastValue("negative list length in " + what);
                size_t n = size_t(nd);
                bool indices = isFace && int(k) == indexProp;
                if (indices && n != 3 && n != 4)
                    in.failAtLastValue(what + " has " + std::to_string(n) +
                                       " vertices; kdar reads triangles and quads only");
                long long idx[4] = {0, 0, 0, 0};
                for (size_t j = 0; j < n; ++j) {
                    double v = in.read(pr.valueType, what);
                    if (indices) {
                        if (v < 0)
                            in.failAtLastValue(what + " has a negative vertex index " +
                                               std::to_string((long long)v));
                        idx[j] = (long long)v;
                    }
                }
                if (indices) {
                    auto u = [&](int j) { return unsigned(idx[j] > 0xFFFFFFFFll ? 0xFFFFFFFFll : idx[j]); };
                    mesh.triangles.emplace_back(u(0), u(1), u(2));
                    if (n == 4) {
                        mesh.triangles.emplace_back(u(0), u(2), u(3));
                        ++mesh.quadCount;
                    }
                }
            }
            if (isVertex) mesh.positions.push_back(p);
            if (isVertex && uvProp[0] >= 0) mesh.uv.push_back(uv);
            if (isVertex && hasNormals) mesh.normals.push_back(n);
        }
    }
    return mesh;
}

PlyMesh readPly(const std::string& path, const std::string& shownPath) {
    const std::string& shown = shownPath.empty() ? path : shownPath;
    std::string bytes, why;
    if (!readInput(path, kMaxPlyBytes, "kdar's limit of " + formatByteLimit(kMaxPlyBytes) + " for a PLY file",
                       bytes, why))
        throw Error(shown + ": cannot open PLY file: " + why);
    return parsePly(bytes, shown);
}

}  // namespace kdar
