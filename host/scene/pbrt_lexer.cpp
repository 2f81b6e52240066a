// pbrt_lexer.cpp — tokenizer for the pbrt-v4 scene subset (see pbrt_lexer.h).
#include "scene/pbrt_lexer.h"

#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "kdar/error.h"

namespace kdar::pbrt {

std::string SourceLoc::str() const {
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string SourceLoc::fileLine() const { return file + ":" + std::to_string(line); }

void fail(const SourceLoc& at, const std::string& what) { throw Error(at.str() + ": " + what); }

std::string Token::shown() const {
    switch (kind) {
        case TokKind::Word: return "'" + text + "'";
        case TokKind::String: return "\"" + text + "\"";
        case TokKind::LBracket: return "'['";
        case TokKind::RBracket: return "']'";
        case TokKind::End: return "end of file";
    }
    return text;
}

Lexer::Lexer(std::string text, std::string file) : text_(std::move(text)), file_(std::move(file)) {}

const Token& Lexer::peek() {
    if (!havePeek_) {
        peeked_ = scan();
        havePeek_ = true;
    }
    return peeked_;
}

Token Lexer::next() {
    if (havePeek_) {
        havePeek_ = false;
        return std::move(peeked_);
    }
    return scan();
}

namespace {
bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
bool endsWord(char c) { return isSpace(c) || c == '[' || c == ']' || c == '"' || c == '#'; }
}  // namespace

Token Lexer::scan() {
    auto advance = [&]() {
        if (text_[pos_] == '\n') {
            ++line_;
            col_ = 1;
        } else {
            ++col_;
        }
        ++pos_;
    };
    // Skip whitespace and comments.
    while (pos_ < text_.size()) {
        char c = text_[pos_];
        if (isSpace(c)) {
            advance();
        } else if (c == '#') {
            while (pos_ < text_.size() && text_[pos_] != '\n') advance();
        } else {
            break;
        }
    }
    Token t;
    t.loc = SourceLoc{file_, line_, col_};
    if (pos_ >= text_.size()) {
        t.kind = TokKind::End;
        return t;
    }
    char c = text_[pos_];
    if (c == '[' || c == ']') {
        t.kind = c == '[' ? TokKind::LBracket : TokKind::RBracket;
        t.text = std::string(1, c);
        advance();
        return t;
    }
    if (c == '"') {
        t.kind = TokKind::String;
        advance();
        while (true) {
            if (pos_ >= text_.size() || text_[pos_] == '\n')
                fail(t.loc, "unterminated string \"" + t.text + "\" (missing closing '\"')");
            char d = text_[pos_];
            if (d == '"') {
                advance();
                break;
            }
            if (d == '\\') {
                advance();
                if (pos_ >= text_.size()) fail(t.loc, "unterminated string \"" + t.text + "\"");
                char e = text_[pos_];
                switch (e) {
                    case 'n': t.text += '\n'; break;
                    case 't': t.text += '\t'; break;
                    case 'b': t.text += '\b'; break;
                    case 'f': t.text += '\f'; break;
                    case 'r': t.text += '\r'; break;
                    case '\\': t.text += '\\'; break;
                    case '\'': t.text += '\''; break;
                    case '"': t.text += '"'; break;
                    default:
                        fail(SourceLoc{file_, line_, col_},
                             std::string("unknown escape '\\") + e + "' in string");
                }
                advance();
                continue;
            }
            t.text += d;
            advance();
        }
        return t;
    }
    t.kind = TokKind::Word;
    while (pos_ < text_.size() && !endsWord(text_[pos_])) {
        t.text += text_[pos_];
        advance();
    }
    return t;
}

bool finiteAsFloat(double x) { return std::isfinite(x) && std::fabs(x) <= double(FLT_MAX); }

const char* const kFloatRangeNote = "kdar computes in single precision: |x| must not exceed 3.4028235e38";

bool parseNumber(const std::string& word, double& out) {
    if (word.empty()) return false;
    char first = word[0];
    // Only things that look numeric: digits, sign, dot, or strtod's nan/inf spellings.
    bool numericStart = (first >= '0' && first <= '9') || first == '-' || first == '+' || first == '.' ||
                        first == 'n' || first == 'N' || first == 'i' || first == 'I';
    if (!numericStart) return false;
    errno = 0;
    char* end = nullptr;
    out = std::strtod(word.c_str(), &end);
    return end == word.c_str() + word.size();
}

}  // namespace kdar::pbrt
