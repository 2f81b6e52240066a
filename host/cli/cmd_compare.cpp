// cmd_compare.cpp — `kdar compare TEST.exr REFERENCE.exr`: MSE, relMSE, PSNR
// and bitwise identity. With --require-identical the exit code says whether
// the files are bitwise identical (0) or not (1), for scripts and tests.
#include <fmt/format.h>

#include "cli/commands.h"
#include "film/compare.h"

namespace kdar::cli {

namespace {

struct CompareOptions {
    std::string test, reference;
    bool requireIdentical = false;
};

}  // namespace

Runner addCompareCommand(CLI::App& app) {
    auto o = std::make_shared<CompareOptions>();
    CLI::App* cmd = app.add_subcommand("compare", "Compare two EXR images (MSE, relMSE, PSNR, bitwise)");
    cmd->add_option("test", o->test, "image to judge")->required();
    cmd->add_option("reference", o->reference, "reference image")->required();
    cmd->add_flag("--require-identical", o->requireIdentical, "exit 1 unless the images are bitwise identical");
    return [o] {
        CompareResult r = compareFiles(o->test, o->reference);
        fmt::print("{}", formatCompare(r));
        return o->requireIdentical && !r.identical ? 1 : 0;
    };
}

}  // namespace kdar::cli
