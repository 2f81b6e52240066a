// scene_sniff.cpp — see scene_sniff.h.
#include "scene/scene_sniff.h"

#include <algorithm>
#include <cstdio>
#include <cctype>

namespace kdar {

namespace {

// Length of the UTF-8 sequence starting at i (0 when it is not valid UTF-8).
size_t utf8Length(const std::string& s, size_t i) {
    const auto u = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = u(i);
    size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c <= 0xDF ? 2 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    for (size_t k = 1; k < n; ++k)
        if ((u(i + k) & 0xC0) != 0x80) return 0;
    // Overlong forms and surrogates are not text either.
    if (n == 3 && ((c == 0xE0 && u(i + 1) < 0xA0) || (c == 0xED && u(i + 1) >= 0xA0))) return 0;
    if (n == 4 && ((c == 0xF0 && u(i + 1) < 0x90) || (c == 0xF4 && u(i + 1) >= 0x90))) return 0;
    return n;
}

// The first word of the first line that is neither blank nor a '#' comment
// (looked for in the first 64 KiB), and its offset.
std::string firstKeyword(const std::string& bytes, size_t& at) {
    const size_t end = std::min<size_t>(bytes.size(), 1 << 16);
    size_t i = 0;
    while (i < end) {
        const char c = bytes[i];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
            ++i;
        } else if (c == '#') {
            while (i < end && bytes[i] != '\n') ++i;
        } else {
            at = i;
            while (i < end && !std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
            return bytes.substr(at, i - at);
        }
    }
    return "";
}

// "file:line:column" of a byte offset, counted as the lexer counts (bytes).
std::string where(const std::string& bytes, const std::string& shown, size_t at) {
    const auto begin = bytes.begin(), stop = bytes.begin() + long(at);
    const long line = 1 + long(std::count(begin, stop, '\n'));
    const size_t lineStart = at == 0 ? 0 : bytes.rfind('\n', at - 1);
    const size_t column = lineStart == std::string::npos || at == 0 ? at + 1 : at - lineStart;
    return shown + ":" + std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace

size_t firstBinaryByte(const std::string& bytes) {
    for (size_t i = 0; i < bytes.size();) {
        const unsigned char c = static_cast<unsigned char>(bytes[i]);
        if (c < 0x80) {
            const bool space = c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
            if ((c < 0x20 && !space) || c == 0x7F) return i;
            ++i;
            continue;
        }
        const size_t n = utf8Length(bytes, i);
        if (n == 0) return i;
        i += n;
    }
    return std::string::npos;
}

std::string whyNotSceneText(const std::string& bytes, const std::string& shown) {
    // Every message begins file:line:column, as every scene error does.
    const std::string lead = ": kdar reads pbrt-v4 scenes; " + shown + " looks like ";
    if (bytes.compare(0, 4, "glTF") == 0)
        return where(bytes, shown, 0) + lead +
               "a binary glTF (.glb) file: convert it to pbrt-v4 (e.g. with a glTF-to-pbrt exporter)";
    // OBJ's and PLY's own keywords never start a pbrt scene (pbrt has no such directives).
    size_t keyAt = 0;
    const std::string key = firstKeyword(bytes, keyAt);
    if (key == "ply")
        return where(bytes, shown, keyAt) + lead +
               "a PLY mesh: reference it from a scene with Shape \"plymesh\" \"string filename\" \"...\"";
    static const char* const objKeys[] = {"v", "vt", "vn", "vp", "f", "o", "g", "s", "mtllib", "usemtl"};
    for (const char* k : objKeys)
        if (key == k)
            return where(bytes, shown, keyAt) + lead +
                   "an OBJ file: convert it to pbrt-v4 (a Shape \"trianglemesh\" or \"plymesh\")";
    if (key.compare(0, 1, "{") == 0 && bytes.find("\"asset\"", keyAt) != std::string::npos)
        return where(bytes, shown, keyAt) + lead +
               "a glTF (JSON) file: convert it to pbrt-v4 (e.g. with a glTF-to-pbrt exporter)";
    const size_t bad = firstBinaryByte(bytes);
    if (bad == std::string::npos) return "";
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", unsigned(static_cast<unsigned char>(bytes[bad])));
    return where(bytes, shown, bad) + ": byte " + hex + " (offset " + std::to_string(bad) +
           "): binary data, not pbrt-v4 scene text (kdar reads pbrt-v4 scenes as text, or gzip-compressed text)";
}

}  // namespace kdar
