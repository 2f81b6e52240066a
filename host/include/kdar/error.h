// error.h — the one exception kdar throws for bad input.
//
// The message is complete and user-facing ("scene.pbrt:12:5: expected ']'");
// the CLI prints it as "kdar: error: <message>" and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace kdar {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace kdar
