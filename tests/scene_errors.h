// scene_errors.h — the message a scene load throws, and a check that it names
// what it must: the scene tests' one way to look at errors.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kdar/error.h"
#include "scene/pbrt_parser.h"

namespace kdar::test {

// The message of the kdar::Error that loading `path` throws ("" if none).
inline std::string loadError(const std::string& path) {
    try {
        loadScene(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// The same for scene text parsed as if read from `path`.
inline std::string parseError(const std::string& text, const std::string& path = "scene.pbrt",
                              const LoadOptions& o = {}) {
    try {
        parseSceneString(text, path, o);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

inline void expectMentions(const std::string& msg, const std::vector<std::string>& needles) {
    EXPECT_FALSE(msg.empty()) << "no error";
    for (const std::string& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
}

}  // namespace kdar::test
