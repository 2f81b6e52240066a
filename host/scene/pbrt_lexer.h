// pbrt_lexer.h — splits pbrt-v4 scene text into tokens that remember where they are.
//
// Every token carries file:line:column so that any later error can name the exact
// place and word (kdar::Error policy, docs/scene-format.md). Comments (# to end of
// line) are skipped; quoted strings honour pbrt's escapes; an unterminated string
// is an error at its opening quote.
#pragma once

#include <string>

namespace kdar::pbrt {

struct SourceLoc {
    std::string file;
    int line = 0;
    int column = 0;
    std::string str() const;       // "file:line:column"
    std::string fileLine() const;  // "file:line"
};

// Throws kdar::Error("file:line:column: what").
[[noreturn]] void fail(const SourceLoc& at, const std::string& what);

enum class TokKind {
    Word,      // unquoted: a directive name, a number, true/false
    String,    // quoted; text holds the unescaped contents
    LBracket,  // [
    RBracket,  // ]
    End,       // end of input
};

struct Token {
    TokKind kind = TokKind::End;
    std::string text;
    SourceLoc loc;
    // How the token looked in the file, for messages: "\"abc\"", "[", "end of file".
    std::string shown() const;
};

class Lexer {
public:
    Lexer(std::string text, std::string file);
    Token next();
    const Token& peek();
    const std::string& file() const { return file_; }

private:
    Token scan();
    std::string text_;
    std::string file_;
    size_t pos_ = 0;
    int line_ = 1;
    int col_ = 1;
    bool havePeek_ = false;
    Token peeked_;
};

// A Word that parses completely as a number (strtod); false otherwise.
bool parseNumber(const std::string& word, double& out);

// kdar computes in single precision: a number read as a double must also be
// finite as a float (|x| <= FLT_MAX), or it would turn into inf or NaN later
// (a Translate 1e39 became an infinite transform and the shape vanished).
bool finiteAsFloat(double x);
// The explanation appended to messages about such numbers.
extern const char* const kFloatRangeNote;

}  // namespace kdar::pbrt
