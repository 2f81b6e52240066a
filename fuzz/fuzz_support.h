// fuzz_support.h — what the three fuzz targets share: a private temporary
// directory for the files a reader must open, and the check that an error
// message names where the input went wrong.
#pragma once

#include <string>

namespace kdar::fuzz {

// A directory made once per process (mkdtemp under $TMPDIR or /tmp) and
// removed at exit. Readers that open files (Include, plymesh, readExr) are
// pointed into it, so that no input makes them read or write elsewhere.
const std::string& privateDir();

// Writes `bytes` to `path`, replacing it; aborts on failure (a broken fuzz
// setup must not look like a clean run).
void writeFile(const std::string& path, const std::string& bytes);

// kdar's error policy (docs/scene-format.md, "Errors"): a message begins with
// the file it is about. When it does not, prints the message and the rule and
// aborts, so that libFuzzer keeps the input as a finding.
void requirePrefix(const std::string& message, const std::string& prefix, const char* rule);

// Whether `s` begins with a "LINE:COLUMN: " position.
bool startsWithLineColumn(const std::string& s);

[[noreturn]] void reject(const std::string& message, const char* rule);

}  // namespace kdar::fuzz
