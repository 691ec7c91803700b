// Line-oriented scanning shared by the OBJ and MTL readers: whitespace-separated tokens over a
// buffer held in memory, numbers through std::from_chars (locale-independent and fast, which
// matters for a 10 MB OBJ).
#pragma once
#include <charconv>
#include <cstddef>
#include <string_view>
#include <system_error>

namespace ilp::scene {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Cursor over one line (no '\n' inside).
class LineScanner {
public:
    explicit LineScanner(std::string_view line) : s_(line) {}

    void skip_blanks() {
        while (i_ < s_.size() && is_blank(s_[i_])) ++i_;
    }
    bool at_end() {
        skip_blanks();
        return i_ >= s_.size() || s_[i_] == '#';
    }
    // Next whitespace-delimited token, empty at the end of the line. A '#' starts a comment.
    std::string_view token() {
        if (at_end()) return {};
        size_t start = i_;
        while (i_ < s_.size() && !is_blank(s_[i_])) ++i_;
        return s_.substr(start, i_ - start);
    }
    // Everything left on the line, blanks trimmed at both ends, comment removed.
    std::string_view rest() {
        if (at_end()) return {};
        size_t start = i_;
        size_t end = s_.find('#', start);
        if (end == std::string_view::npos) end = s_.size();
        while (end > start && is_blank(s_[end - 1])) --end;
        i_ = s_.size();
        return s_.substr(start, end - start);
    }

private:
    std::string_view s_;
    size_t i_ = 0;
};

// Parses the whole token as a float; false if it is not exactly one number. Accepts a leading
// '+', which from_chars does not. "nan"/"inf" parse: callers check finiteness themselves so they
// can say so.
inline bool parse_float(std::string_view t, float& out) {
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    if (t.empty()) return false;
    auto r = std::from_chars(t.data(), t.data() + t.size(), out);
    return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

// Parses a leading integer of t (stops at '/' or the end); returns the number of chars used, 0
// when there is no integer.
inline size_t parse_int_prefix(std::string_view t, long long& out) {
    const char* b = t.data();
    const char* e = b + t.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, out);
    if (r.ec != std::errc()) return 0;
    return static_cast<size_t>(r.ptr - t.data());
}

// Splits a buffer into lines; calls f(line_number, line) for each.
template <typename F>
void for_each_line(std::string_view text, F&& f) {
    size_t pos = 0;
    int line = 0;
    while (pos < text.size()) {
        size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos) nl = text.size();
        ++line;
        f(line, text.substr(pos, nl - pos));
        pos = nl + 1;
    }
}

}  // namespace ilp::scene
