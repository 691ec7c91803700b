#include "core/json_guard.hpp"

#include <map>
#include <vector>

#include "ilp/error.hpp"

namespace ilp::core {

namespace {

void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xF0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3F));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

bool hex4(const std::string& s, size_t at, unsigned& v) {
    if (at + 4 > s.size()) return false;
    v = 0;
    for (size_t k = at; k < at + 4; ++k) {
        const char c = s[k];
        v <<= 4;
        if (c >= '0' && c <= '9') v |= unsigned(c - '0');
        else if (c >= 'a' && c <= 'f') v |= unsigned(c - 'a' + 10);
        else if (c >= 'A' && c <= 'F') v |= unsigned(c - 'A' + 10);
        else return false;
    }
    return true;
}

// At the opening quote; leaves `i` on the closing one. Decodes escapes (keys compare by their
// value: "\u0074arget" is "target"). False on text that is not a JSON string.
bool read_string(const std::string& s, size_t& i, std::string& out) {
    for (++i; i < s.size(); ++i) {
        const char c = s[i];
        if (c == '"') return true;
        if (static_cast<unsigned char>(c) < 0x20) return false;
        if (c != '\\') {
            out += c;
            continue;
        }
        if (++i >= s.size()) return false;
        switch (s[i]) {
            case '"': out += '"'; break;
            case '\\': out += '\\'; break;
            case '/': out += '/'; break;
            case 'b': out += '\b'; break;
            case 'f': out += '\f'; break;
            case 'n': out += '\n'; break;
            case 'r': out += '\r'; break;
            case 't': out += '\t'; break;
            case 'u': {
                unsigned cp = 0;
                if (!hex4(s, i + 1, cp)) return false;
                i += 4;
                if (cp >= 0xD800 && cp < 0xDC00 && i + 2 < s.size() && s[i + 1] == '\\' && s[i + 2] == 'u') {
                    unsigned lo = 0;
                    if (hex4(s, i + 3, lo) && lo >= 0xDC00 && lo < 0xE000) {
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                        i += 6;
                    }
                }
                append_utf8(out, cp);
                break;
            }
            default: return false;
        }
    }
    return false;
}

struct Frame {
    bool object = false;
    bool want_key = false;            // objects: the next string is a key
    size_t index = 0;                 // arrays: the element being read
    std::string key;                  // objects: the member being read
    std::map<std::string, int> keys;  // objects: key -> line of its first occurrence
};

std::string path_of(const std::vector<Frame>& stack, const std::string& last_key) {
    std::string p;
    for (size_t k = 0; k + 1 < stack.size(); ++k) {
        if (stack[k].object) p += (p.empty() ? "" : ".") + stack[k].key;
        else p += "[" + std::to_string(stack[k].index) + "]";
    }
    return p.empty() ? last_key : p + "." + last_key;
}

}  // namespace

void check_json_structure(const std::string& s, const std::string& source, int max_depth) {
    std::vector<Frame> stack;
    int line = 1;
    size_t line_start = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        const char c = s[i];
        if (c == '\n') {
            ++line;
            line_start = i + 1;
        } else if (c == '"') {
            std::string text;
            if (!read_string(s, i, text)) return;  // not JSON: the parser says where
            if (!stack.empty() && stack.back().object && stack.back().want_key) {
                Frame& f = stack.back();
                f.want_key = false;
                const auto [it, fresh] = f.keys.emplace(text, line);
                if (!fresh)
                    throw Error(source, line,
                                path_of(stack, text) + ": duplicate key (first given on line " +
                                    std::to_string(it->second) +
                                    "); each key may appear once in an object, remove one of them");
                f.key = text;
            }
        } else if (c == '{' || c == '[') {
            if (stack.size() >= size_t(max_depth))
                throw Error(source, line,
                            "column " + std::to_string(i - line_start + 1) + ": JSON nested deeper than " +
                                std::to_string(max_depth) + " levels (an ilp file needs a handful)");
            Frame f;
            f.object = c == '{';
            f.want_key = f.object;
            stack.push_back(std::move(f));
        } else if (c == '}' || c == ']') {
            if (stack.empty()) return;
            stack.pop_back();
        } else if (c == ',') {
            if (stack.empty()) return;
            if (stack.back().object) stack.back().want_key = true;
            else ++stack.back().index;
        }
    }
}

}  // namespace ilp::core
