// run_cli.h — runs the kdar binary built beside the tests (KDAR_CLI) and
// captures its exit code and its stdout and stderr together.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace kdar::test {

struct CliRun {
    int exitCode;
    std::string output;  // stdout and stderr together
};

inline CliRun runKdar(const std::string& args) {
    std::string cmd = std::string(KDAR_CLI) + " " + args + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    while (size_t n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
    int status = pclose(pipe);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace kdar::test
