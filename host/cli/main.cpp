// main.cpp — the kdar command line: builds the CLI11 app from the subcommands
// (cli/cmd_*.cpp), runs the chosen one, and turns kdar::Error into one clear
// message and exit code 1 (usage errors too). No rendering logic lives here.
// Under mpirun (docs/scale-out.md) only `render` runs; a message every rank
// would print alike is printed by rank 0, and a failure goes through
// MpiSession::fail (one message, no output, every rank ends).
#include <cstdio>
#include <exception>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "kdar/error.h"
#include "scaleout/mpi_session.h"

int main(int argc, char** argv) {
    std::unique_ptr<kdar::scaleout::MpiSession> mpi;
    try {
        mpi = std::make_unique<kdar::scaleout::MpiSession>(&argc, &argv);
    } catch (const kdar::Error& e) {
        fmt::print(stderr, "kdar: error: {}\n", e.what());
        return 1;
    }
    const bool distributed = mpi->distributed();
    const bool quiet = distributed && mpi->rank() != 0;  // the same message as rank 0's

    CLI::App app{"kdar — kd-tree parallel adaptive rendering (Liu, Wu & Zheng 2012)", "kdar"};
    app.set_version_flag("--version", std::string("kdar ") + KDAR_VERSION);
    app.require_subcommand(1);

    kdar::cli::Runner render = kdar::cli::addRenderCommand(app);
    kdar::cli::Runner info = kdar::cli::addInfoCommand(app);
    kdar::cli::Runner compare = kdar::cli::addCompareCommand(app);
    kdar::cli::Runner crosscheck = kdar::cli::addCrosscheckCommand(app);
    kdar::cli::Runner bench = kdar::cli::addBenchCommand(app);
    kdar::cli::Runner reference = kdar::cli::addReferenceCommand(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version (exit code 0) print as CLI11 does; a usage error is
        // one line in kdar's own format, exit 1, like every other bad input.
        if (e.get_exit_code() == 0) return quiet ? 0 : app.exit(e);
        if (quiet) return 1;
        const auto subs = app.get_subcommands();
        const std::string command = subs.empty() ? "kdar" : "kdar " + subs.front()->get_name();
        fmt::print(stderr, "kdar: error: {}\nkdar: '{} --help' lists the options\n", kdar::abbreviated(e.what()),
                   command);
        return 1;
    }
    if (distributed && app.get_subcommands().front()->get_name() != "render") {
        if (!quiet)
            fmt::print(stderr, "kdar: error: kdar {} under mpirun ({} ranks): only `kdar render` is distributed; run it as "
                               "one process\n",
                       app.get_subcommands().front()->get_name(), mpi->size());
        return 1;
    }
    try {
        for (const CLI::App* sub : app.get_subcommands()) {
            const std::string& name = sub->get_name();
            if (name == "render") return render();
            if (name == "info") return info();
            if (name == "compare") return compare();
            if (name == "crosscheck") return crosscheck();
            if (name == "bench") return bench();
            if (name == "reference") return reference();
        }
    } catch (const kdar::Error& e) {
        if (distributed) return kdar::scaleout::MpiSession::isPeerFailure(e) ? 1 : mpi->fail(e.what());
        fmt::print(stderr, "kdar: error: {}\n", kdar::abbreviated(e.what()));
        return 1;
    } catch (const std::exception& e) {
        if (distributed) return mpi->fail(std::string("internal error: ") + e.what()) + 1;
        fmt::print(stderr, "kdar: internal error: {}\n", kdar::abbreviated(e.what()));
        return 2;
    }
    return 1;
}
