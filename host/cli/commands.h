// commands.h — each subcommand registers its options on the CLI11 app and
// returns the function that runs it (after parsing). One file per command.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace kdar::cli {

using Runner = std::function<int()>;

Runner addRenderCommand(CLI::App& app);
Runner addInfoCommand(CLI::App& app);
Runner addCompareCommand(CLI::App& app);
Runner addCrosscheckCommand(CLI::App& app);
Runner addBenchCommand(CLI::App& app);
Runner addReferenceCommand(CLI::App& app);

// The scene `kdar render` and `kdar info` use when given none.
std::string defaultScenePath();

}  // namespace kdar::cli
