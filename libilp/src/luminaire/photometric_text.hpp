// Reading the text of a photometric file: lines (CR LF or LF, a UTF-8 byte order mark dropped)
// and numbers that know the line they came from, so that every error names file and line.
#pragma once
#include <string>
#include <vector>

namespace ilp {
namespace luminaire {

struct TextLine {
    std::string text;  // without the line break, trailing blanks removed
    int number = 0;    // 1-based
};

std::vector<TextLine> split_lines(const std::string& text);

// Numbers separated by blanks or commas across lines [first, end) of `lines`.
class NumberStream {
public:
    NumberStream(const std::vector<TextLine>& lines, size_t first, std::string source);
    // The next number, named `what` in errors: "file:line: <what>: '<token>' is not a number",
    // "<what> is not finite", "the file ends before <what>".
    double next(const std::string& what);
    // next(), which must be a whole number within [lo, hi].
    long next_count(const std::string& what, long lo, long hi);
    int line() const { return line_; }     // line of the last number read (or where reading stands)
    bool at_end();                          // no number left
    const std::string& source() const { return source_; }

private:
    bool fill();
    const std::vector<TextLine>& lines_;
    size_t index_;
    std::string source_;
    std::vector<std::string> tokens_;
    size_t token_ = 0;
    int line_ = 0;
};

// A number on its own (a EULUMDAT field): blanks around it allowed, a decimal comma accepted.
// Throws ilp::Error(source, line, ...) naming `what`.
double parse_number(const std::string& text, const std::string& source, int line,
                    const std::string& what);

}  // namespace luminaire
}  // namespace ilp
