// checks.h — option validators whose messages say what is wanted (CLI11's
// PositiveNumber prints "not in range 0.000000 to <DBL_MAX written out>").
#pragma once

#include <cerrno>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace kdar::cli {

// v as a whole number in long long's range (false: not one).
inline bool wholeNumber(const std::string& v, long long& n) {
    errno = 0;
    char* end = nullptr;
    n = std::strtoll(v.c_str(), &end, 10);
    return !v.empty() && *end == '\0' && errno == 0;
}

// A whole number of at least 1 (samples per pixel, spp lists, reference spp).
inline CLI::Validator atLeastOne() {
    return CLI::Validator(
        [](std::string& v) -> std::string {
            long long n = 0;
            if (!wholeNumber(v, n)) return "'" + v + "' is not a whole number";
            if (n < 1) return "must be at least 1, not " + v;
            return "";
        },
        "INT>=1");
}

// A real number above 0 (thresholds).
inline CLI::Validator aboveZero() {
    return CLI::Validator(
        [](std::string& v) -> std::string {
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (v.empty() || *end != '\0') return "'" + v + "' is not a number";
            if (!(x > 0.0)) return "must be above 0, not " + v;
            return "";
        },
        "NUMBER>0");
}

// A 32-bit seed: a whole number in 0..4294967295 (CLI11 alone says only
// "Could not convert" for -1 or 2^32).
inline CLI::Validator seed32() {
    return CLI::Validator(
        [](std::string& v) -> std::string {
            long long n = 0;
            if (!wholeNumber(v, n) || n < 0 || n > 4294967295LL) return "must be a whole number in 0..4294967295, not " + v;
            return "";
        },
        "UINT32");
}

}  // namespace kdar::cli
