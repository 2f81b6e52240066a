// default_scene.cpp — where `kdar render` finds scenes/default.pbrt: next to the
// binary's parent (build/kdar → scenes/), else in the source tree it was built from.
#include <filesystem>

#include <unistd.h>

#include "cli/commands.h"

namespace kdar::cli {

std::string defaultScenePath() {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        fs::path candidate = exe.parent_path().parent_path() / "scenes" / "default.pbrt";
        if (fs::exists(candidate, ec)) return candidate.string();
    }
    return std::string(KDAR_SOURCE_DIR) + "/scenes/default.pbrt";
}

}  // namespace kdar::cli
