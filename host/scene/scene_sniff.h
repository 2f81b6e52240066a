// scene_sniff.h — recognises input that is not pbrt-v4 scene text before the
// lexer sees it.
//
// Why: the lexer takes any run of non-space bytes as a word, so a binary file,
// an OBJ mesh or a glTF file given as the scene used to fail with "unknown
// directive" and the raw bytes in the message (terminal garbage for binary
// data). One clear sentence saying what the file looks like helps more.
#pragma once

#include <cstddef>
#include <string>

namespace kdar {

// The offset of the first byte that cannot occur in text: a control character
// other than tab, newline, carriage return, form feed or vertical tab, DEL, or a
// byte that is not part of valid UTF-8. `npos` when there is none.
size_t firstBinaryByte(const std::string& bytes);

// "" when `bytes` may be pbrt scene text; otherwise the complete message,
// beginning file:line:column like every scene error, e.g.
// "mesh.obj:1:1: kdar reads pbrt-v4 scenes; mesh.obj looks like an OBJ file: ..." or
// "scene.pbrt:2:1: byte 0x00 (offset 11): binary data, not pbrt-v4 scene text ...".
// `shown` names the file.
std::string whyNotSceneText(const std::string& bytes, const std::string& shown);

}  // namespace kdar
