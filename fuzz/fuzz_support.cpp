// fuzz_support.cpp — see fuzz_support.h.
#include "fuzz_support.h"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace kdar::fuzz {

namespace {
std::string g_dir;

void removeDir() {
    std::error_code ec;
    if (!g_dir.empty()) std::filesystem::remove_all(g_dir, ec);
}
}  // namespace

const std::string& privateDir() {
    if (g_dir.empty()) {
        const char* tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/kdar-fuzz-XXXXXX";
        if (!::mkdtemp(pattern.data())) {
            std::perror("kdar fuzz: mkdtemp");
            std::abort();
        }
        g_dir = pattern;
        std::atexit(removeDir);
    }
    return g_dir;
}

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
        std::fprintf(stderr, "kdar fuzz: cannot write %s\n", path.c_str());
        std::abort();
    }
}

bool startsWithLineColumn(const std::string& s) {
    size_t i = 0;
    for (int part = 0; part < 2; ++part) {
        size_t digits = 0;
        while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
        if (digits == 0 || i >= s.size() || s[i] != ':') return false;
        ++i;
    }
    return i < s.size() && s[i] == ' ';
}

void reject(const std::string& message, const char* rule) {
    std::fprintf(stderr, "kdar fuzz: error message breaks the rule \"%s\":\n%s\n", rule, message.c_str());
    std::abort();
}

void requirePrefix(const std::string& message, const std::string& prefix, const char* rule) {
    if (message.compare(0, prefix.size(), prefix) != 0) reject(message, rule);
}

}  // namespace kdar::fuzz
