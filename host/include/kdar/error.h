// error.h — the one exception kdar throws for bad input.
//
// The message is complete and user-facing ("scene.pbrt:12:5: expected ']'");
// the CLI prints it as "kdar: error: <message>" and exits non-zero.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace kdar {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// The sampler's memory budget (--mem) cannot hold the render as asked: fewer
// samples would fit. Thrown before any sampling work that would be lost; a
// caller choosing the sample count itself (--time-budget) may retry with fewer.
class MemoryBudgetError : public Error {
public:
    using Error::Error;
};

// A message for a terminal: text longer than maxChars keeps its head (where the
// file:line and the option are) and its tail, and says how much was cut, so a
// 10 MB token in a scene or on the command line is not echoed whole.
inline std::string abbreviated(const std::string& text, std::size_t maxChars = 400) {
    if (text.size() <= maxChars) return text;
    const std::size_t tail = maxChars / 4, head = maxChars - tail;
    return text.substr(0, head) + " [... " + std::to_string(text.size() - head - tail) + " characters ...] " +
           text.substr(text.size() - tail);
}

}  // namespace kdar
