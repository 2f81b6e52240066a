// main.cpp — the kdar command line: builds the CLI11 app from the subcommands
// (cli/cmd_*.cpp), runs the chosen one, and turns kdar::Error into one clear
// message and exit code 1. No rendering logic lives here.
#include <cstdio>
#include <exception>

#include <fmt/format.h>

#include "cli/commands.h"
#include "kdar/error.h"

int main(int argc, char** argv) {
    CLI::App app{"kdar — kd-tree parallel adaptive rendering (Liu, Wu & Zheng 2012)", "kdar"};
    app.set_version_flag("--version", std::string("kdar ") + KDAR_VERSION);
    app.require_subcommand(1);
    app.failure_message(CLI::FailureMessage::help);

    kdar::cli::Runner render = kdar::cli::addRenderCommand(app);
    kdar::cli::Runner info = kdar::cli::addInfoCommand(app);
    kdar::cli::Runner compare = kdar::cli::addCompareCommand(app);
    kdar::cli::Runner crosscheck = kdar::cli::addCrosscheckCommand(app);
    kdar::cli::Runner bench = kdar::cli::addBenchCommand(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        for (const CLI::App* sub : app.get_subcommands()) {
            const std::string& name = sub->get_name();
            if (name == "render") return render();
            if (name == "info") return info();
            if (name == "compare") return compare();
            if (name == "crosscheck") return crosscheck();
            if (name == "bench") return bench();
        }
    } catch (const kdar::Error& e) {
        fmt::print(stderr, "kdar: error: {}\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        fmt::print(stderr, "kdar: internal error: {}\n", e.what());
        return 2;
    }
    return 1;
}
