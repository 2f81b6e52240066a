// run_cli.h — runs the kdar binary built beside the tests (KDAR_CLI) and
// captures its exit code and its stdout and stderr together. Under the Vulkan
// validation layer (ctest's vulkan_sync_validation runs the Vulkan tests with
// it, and the kdar processes they start inherit it) a validation message the
// process printed ("kdar: vulkan ...", host/vk/message_log.cpp) fails the test,
// as tests/vulkan_fixture.h fails an in-process test on any.
#pragma once

#include <sys/wait.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
    const char* layers = std::getenv("VK_INSTANCE_LAYERS");
    if (layers && std::strstr(layers, "VK_LAYER_KHRONOS_validation") && out.find("kdar: vulkan ") != std::string::npos)
        ADD_FAILURE() << "validation messages from `kdar " << args << "`:\n" << out;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace kdar::test
