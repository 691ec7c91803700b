#include "core/json_lines.hpp"

#include <cctype>

namespace ilp {
namespace core {

namespace {

// A forgiving recursive-descent walk: the text has already been parsed by nlohmann, so errors
// here only end the walk early (positions found so far are still useful).
struct Walker {
    const std::string& s;
    size_t i = 0;
    int line = 1;
    std::map<std::string, int>& out;

    void skip_ws() {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) {
            if (s[i] == '\n') ++line;
            ++i;
        }
    }
    std::string read_string() {  // at '"'; returns the raw content (escapes kept except \")
        std::string r;
        ++i;
        while (i < s.size() && s[i] != '"') {
            if (s[i] == '\\' && i + 1 < s.size()) {
                r += s[i + 1];
                i += 2;
                continue;
            }
            if (s[i] == '\n') ++line;
            r += s[i++];
        }
        ++i;
        return r;
    }
    bool value(const std::string& path) {
        skip_ws();
        if (i >= s.size()) return false;
        char c = s[i];
        if (c == '{') {
            ++i;
            for (;;) {
                skip_ws();
                if (i >= s.size()) return false;
                if (s[i] == '}') { ++i; return true; }
                if (s[i] == ',') { ++i; continue; }
                if (s[i] != '"') return false;
                int key_line = line;
                std::string key = read_string();
                std::string child = path.empty() ? key : path + "." + key;
                if (!out.count(child)) out[child] = key_line;
                skip_ws();
                if (i >= s.size() || s[i] != ':') return false;
                ++i;
                if (!value(child)) return false;
            }
        }
        if (c == '[') {
            ++i;
            size_t index = 0;
            for (;;) {
                skip_ws();
                if (i >= s.size()) return false;
                if (s[i] == ']') { ++i; return true; }
                if (s[i] == ',') { ++i; continue; }
                std::string child = path + "[" + std::to_string(index++) + "]";
                if (!out.count(child)) out[child] = line;
                if (!value(child)) return false;
            }
        }
        if (c == '"') {
            read_string();
            return true;
        }
        while (i < s.size() && s[i] != ',' && s[i] != '}' && s[i] != ']' &&
               !std::isspace(static_cast<unsigned char>(s[i])))
            ++i;
        return true;
    }
};

}  // namespace

std::map<std::string, int> json_lines(const std::string& text) {
    std::map<std::string, int> out;
    Walker w{text, 0, 1, out};
    w.skip_ws();
    out[""] = w.line;
    w.value("");
    return out;
}

}  // namespace core
}  // namespace ilp
