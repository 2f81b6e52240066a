// pbrt_parser.h — loads the pbrt-v4 scene subset kdar supports into a Scene.
//
// The subset, what is approximated and how, the motion rule and the error policy
// are in docs/scene-format.md. Anything unsupported throws kdar::Error naming
// file:line:column and the offending word; anything approximated is appended to
// Scene::approximations as "file:line: what" (an error with strict loading).
#pragma once

#include <string>

#include "scene/scene.h"

namespace kdar {

struct LoadOptions {
    bool strict = false;  // approximations become errors
};

// Reads a scene file. Relative paths inside it (Include, plymesh filenames)
// resolve against the directory of `path`, as in pbrt-v4.
Scene loadScene(const std::string& path, const LoadOptions& options = {});

// The same from text in memory; `virtualPath` names the text in messages and its
// directory anchors relative paths.
Scene parseSceneString(const std::string& text, const std::string& virtualPath, const LoadOptions& options = {});

}  // namespace kdar
