// Lines and located numbers of photometric files (photometric_text.hpp).
#include "luminaire/photometric_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "ilp/error.hpp"
#include "core/number_text.hpp"

namespace ilp {
namespace luminaire {
namespace {

// Parses a whole token as a number; false when it is not one.
bool whole_number(const std::string& token, double& value) {
    if (token.empty()) return false;
    const char* b = token.data();
    const char* e = b + token.size();
    if (*b == '+') ++b;  // from_chars takes no leading '+'
    const auto r = std::from_chars(b, e, value);
    return r.ec == std::errc() && r.ptr == e;
}

std::string shown_number(double v) {
    return ::ilp::core::printf_number("%g", v);
}

std::string quoted_token(const std::string& token) {
    return "'" + (token.size() > 40 ? token.substr(0, 40) + "..." : token) + "'";
}

}  // namespace

std::vector<TextLine> split_lines(const std::string& text) {
    std::vector<TextLine> lines;
    size_t pos = 0;
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;
    int number = 1;
    while (pos <= text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(pos, end - pos);
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
            line.pop_back();
        lines.push_back({line, number++});
        if (end == text.size()) break;
        pos = end + 1;
    }
    while (!lines.empty() && lines.back().text.empty()) lines.pop_back();
    return lines;
}

NumberStream::NumberStream(const std::vector<TextLine>& lines, size_t first, std::string source)
    : lines_(lines), index_(first), source_(std::move(source)) {
    line_ = first < lines.size() ? lines[first].number : (lines.empty() ? 0 : lines.back().number);
}

bool NumberStream::fill() {
    while (token_ >= tokens_.size()) {
        if (index_ >= lines_.size()) return false;
        const TextLine& l = lines_[index_++];
        line_ = l.number;
        tokens_.clear();
        token_ = 0;
        std::string cur;
        for (char ch : l.text) {
            if (ch == ' ' || ch == '\t' || ch == ',') {
                if (!cur.empty()) tokens_.push_back(cur);
                cur.clear();
            } else {
                cur += ch;
            }
        }
        if (!cur.empty()) tokens_.push_back(cur);
    }
    return true;
}

bool NumberStream::at_end() { return !fill(); }

double NumberStream::next(const std::string& what) {
    if (!fill()) throw Error(source_, line_, "the file ends before " + what);
    const std::string& token = tokens_[token_++];
    double v = 0;
    if (!whole_number(token, v)) throw Error(source_, line_, what + ": " + quoted_token(token) + " is not a number");
    if (!std::isfinite(v)) throw Error(source_, line_, what + ": " + quoted_token(token) + " is not finite");
    return v;
}

long NumberStream::next_count(const std::string& what, long lo, long hi) {
    const double v = next(what);
    if (v != std::floor(v) || v < double(lo) || v > double(hi))
        throw Error(source_, line_, what + " must be a whole number from " + std::to_string(lo) + " to " +
                                        std::to_string(hi) + " (found " + shown_number(v) + ")");
    return long(v);
}

double parse_number(const std::string& text, const std::string& source, int line, const std::string& what) {
    size_t b = 0, e = text.size();
    while (b < e && (text[b] == ' ' || text[b] == '\t')) ++b;
    while (e > b && (text[e - 1] == ' ' || text[e - 1] == '\t')) --e;
    std::string token = text.substr(b, e - b);
    if (token.find('.') == std::string::npos)
        for (char& ch : token)
            if (ch == ',') ch = '.';
    double v = 0;
    if (token.empty()) throw Error(source, line, what + ": the line is empty (a number is expected)");
    if (!whole_number(token, v)) throw Error(source, line, what + ": " + quoted_token(token) + " is not a number");
    if (!std::isfinite(v)) throw Error(source, line, what + ": " + quoted_token(token) + " is not finite");
    return v;
}

}  // namespace luminaire
}  // namespace ilp
