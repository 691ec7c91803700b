#include "scene/off_body_check.hpp"

#include <vector>

#include "ilp/error.hpp"
#include "scene/text_scan.hpp"

namespace ilp::scene {

void check_off_body(const std::string& path, std::string_view data) {
    struct Line {
        int number;
        std::string_view text;
    };
    std::vector<Line> lines;  // non-blank, comments stripped
    bool binary = false;
    for_each_line(data, [&](int l, std::string_view text) {
        text = text.substr(0, text.find('#'));
        LineScanner s(text);
        if (s.token().empty()) return;
        if (lines.empty() && text.find("BINARY") != std::string_view::npos) binary = true;
        lines.push_back({l, text});
    });
    if (binary || lines.empty()) return;
    // The magic, then the counts V F [E] on the same line or the next ones (check_header read
    // them already; read again here to know where the body starts).
    size_t li = 0;
    long long counts[2] = {-1, -1};
    int found = 0;
    {
        LineScanner s(lines[0].text);
        s.token();
        for (std::string_view t = s.token(); !t.empty() && found < 2; t = s.token()) parse_int_prefix(t, counts[found++]);
        ++li;
        while (found < 2 && li < lines.size()) {
            LineScanner c(lines[li++].text);
            for (std::string_view t = c.token(); !t.empty() && found < 2; t = c.token()) parse_int_prefix(t, counts[found++]);
        }
    }
    if (found < 2) return;  // check_header reports missing counts
    auto number = [](std::string_view t) {
        float x = 0;
        return parse_float(t, x);
    };
    for (long long v = 0; v < counts[0]; ++v, ++li) {
        if (li >= lines.size())
            throw Error(path, lines.back().number, "OFF data ends at vertex " + std::to_string(v + 1) + " of " +
                                                       std::to_string(counts[0]) + " (truncated file)");
        LineScanner s(lines[li].text);
        for (int k = 0; k < 3; ++k) {
            const std::string_view t = s.token();
            if (!number(t))
                throw Error(path, lines[li].number, "OFF vertex " + std::to_string(v + 1) + ": '" +
                                                        std::string(t.substr(0, 24)) + "' is not a coordinate");
        }
    }
    for (long long f = 0; f < counts[1]; ++f, ++li) {
        const std::string where = "OFF face " + std::to_string(f + 1) + " of " + std::to_string(counts[1]);
        if (li >= lines.size()) throw Error(path, lines.back().number, where + ": the data ends (truncated file)");
        LineScanner s(lines[li].text);
        const std::string_view t = s.token();
        long long n = -1;
        if (parse_int_prefix(t, n) != t.size() || n < 0)
            throw Error(path, lines[li].number, where + ": the vertex count '" + std::string(t.substr(0, 24)) +
                                                    "' is not a non-negative integer");
        for (long long k = 0; k < n; ++k) {
            const std::string_view i = s.token();
            long long idx = -1;
            if (i.empty() || parse_int_prefix(i, idx) != i.size())
                throw Error(path, lines[li].number, where + ": says " + std::to_string(n) + " vertices but index " +
                                                        std::to_string(k + 1) + " is " +
                                                        (i.empty() ? std::string("missing") : "'" + std::string(i.substr(0, 24)) + "'"));
        }
    }
}

}  // namespace ilp::scene
