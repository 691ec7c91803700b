#include "scene/ply_body_check.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "ilp/error.hpp"
#include "scene/text_scan.hpp"

namespace ilp::scene {

namespace {

struct Property {
    bool list = false;
    bool count_signed = false;  // the list count's type is signed (binary)
    int count_size = 0;  // bytes of the list count (binary)
    int value_size = 0;  // bytes of the value, or of each list entry
};

struct Element {
    std::string name;
    long long count = 0;
    std::vector<Property> properties;
};

int type_size(std::string_view t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
}

bool is_signed(std::string_view t) {
    return t == "char" || t == "short" || t == "int" || t == "int8" || t == "int16" || t == "int32";
}

// Whitespace-separated tokens with their line numbers (ASCII bodies).
class Tokens {
public:
    Tokens(std::string_view text, int first_line) : s_(text), line_(first_line), token_line_(first_line) {}
    bool next(std::string_view& out) {
        while (i_ < s_.size() && (is_blank(s_[i_]) || s_[i_] == '\n')) {
            if (s_[i_] == '\n') ++line_;
            ++i_;
        }
        if (i_ >= s_.size()) return false;
        token_line_ = line_;
        const size_t b = i_;
        while (i_ < s_.size() && !is_blank(s_[i_]) && s_[i_] != '\n') ++i_;
        out = s_.substr(b, i_ - b);
        return true;
    }
    int line() const { return token_line_; }  // of the last token returned (where the data stopped)

private:
    std::string_view s_;
    size_t i_ = 0;
    int line_;
    int token_line_ = 0;
};

}  // namespace

void check_ply_body(const std::string& path, std::string_view header, std::string_view body) {
    std::vector<Element> elements;
    // The header was validated line by line by the caller; this is only the reading of it that
    // the walk needs.
    bool binary = false, big_endian = false;
    int header_lines = 0;
    for_each_line(header, [&](int l, std::string_view text) {
        header_lines = l;
        LineScanner s(text);
        const std::string_view k = s.token();
        if (k == "format") {
            const std::string_view f = s.token();
            binary = f != "ascii";
            big_endian = f == "binary_big_endian";
        } else if (k == "element") {
            Element e;
            e.name = std::string(s.token());
            parse_int_prefix(s.token(), e.count);
            elements.push_back(std::move(e));
        } else if (k == "property" && !elements.empty()) {
            Property p;
            std::string_view t = s.token();
            if (t == "list") {
                p.list = true;
                const std::string_view ct = s.token();
                p.count_signed = is_signed(ct);
                p.count_size = type_size(ct);
                p.value_size = type_size(s.token());
            } else {
                p.value_size = type_size(t);
            }
            elements.back().properties.push_back(p);
        }
    });
    // end_header's own line follows the header text.
    const int first_body_line = header_lines + 2;

    auto where = [&](const Element& e, long long k) {
        return "element '" + e.name + "' " + std::to_string(k + 1) + " of " + std::to_string(e.count);
    };
    if (!binary) {
        Tokens tok(body, first_body_line);
        std::string_view t;
        for (const Element& e : elements) {
            for (long long k = 0; k < e.count; ++k) {
                for (const Property& p : e.properties) {
                    if (!tok.next(t)) throw Error(path, tok.line(), "PLY data ends inside " + where(e, k) + " (truncated file)");
                    if (p.list) {
                        long long n = -1;
                        if (parse_int_prefix(t, n) != t.size() || n < 0 || double(n) * 2.0 > double(body.size()))
                            throw Error(path, tok.line(), "PLY list count '" + std::string(t.substr(0, 24)) + "' in " + where(e, k) +
                                                              " is not a count that fits in the file");
                        for (long long v = 0; v < n; ++v) {
                            float x = 0;
                            if (!tok.next(t)) throw Error(path, tok.line(), "PLY data ends inside " + where(e, k) + " (truncated file)");
                            if (!parse_float(t, x))
                                throw Error(path, tok.line(), "PLY value '" + std::string(t.substr(0, 24)) + "' in " + where(e, k) + " is not a number");
                        }
                    } else {
                        float x = 0;
                        if (!parse_float(t, x))
                            throw Error(path, tok.line(), "PLY value '" + std::string(t.substr(0, 24)) + "' in " + where(e, k) + " is not a number");
                    }
                }
            }
        }
        return;
    }
    // Binary: sizes only; list counts read in the file's byte order.
    const bool host_big = [] {
        const uint16_t one = 1;
        unsigned char b;
        std::memcpy(&b, &one, 1);
        return b == 0;
    }();
    size_t at = 0;
    for (const Element& e : elements) {
        for (long long k = 0; k < e.count; ++k) {
            for (const Property& p : e.properties) {
                const bool sgn = p.count_signed;
                if (!p.list) {
                    if (body.size() - at < size_t(p.value_size)) throw Error(path, 0, "PLY data ends inside " + where(e, k) + " (truncated file)");
                    at += size_t(p.value_size);
                    continue;
                }
                if (body.size() - at < size_t(p.count_size)) throw Error(path, 0, "PLY data ends inside " + where(e, k) + " (truncated file)");
                unsigned char b[8] = {0};
                std::memcpy(b, body.data() + at, size_t(p.count_size));
                if (big_endian != host_big)
                    for (int x = 0; x < p.count_size / 2; ++x) std::swap(b[x], b[p.count_size - 1 - x]);
                long long n = 0;
                if (p.count_size == 1) n = sgn ? (long long)int8_t(b[0]) : (long long)b[0];
                else if (p.count_size == 2) { uint16_t v; std::memcpy(&v, b, 2); n = sgn ? (long long)int16_t(v) : (long long)v; }
                else if (p.count_size == 4) { uint32_t v; std::memcpy(&v, b, 4); n = sgn ? (long long)int32_t(v) : (long long)v; }
                else throw Error(path, 0, "PLY list count of " + where(e, k) + " is not an integer type");
                at += size_t(p.count_size);
                if (n < 0 || double(n) * double(p.value_size) > double(body.size() - at))
                    throw Error(path, 0, "PLY list count " + std::to_string(n) + " in " + where(e, k) + " does not fit in the file");
                at += size_t(n) * size_t(p.value_size);
            }
        }
    }
}

}  // namespace ilp::scene
