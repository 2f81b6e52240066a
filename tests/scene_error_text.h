// scene_error_text.h — the error a pbrt-v4 scene given as text is refused with
// ("(no error)" when it parses): the parser tests' way to check a message's
// location and words.
#pragma once

#include <string>

#include "kdar/error.h"
#include "scene/pbrt_parser.h"

namespace kdar::test {

inline std::string sceneErrorOf(const std::string& text, const std::string& sceneName) {
    try {
        (void)parseSceneString(text, sceneName);
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace kdar::test
