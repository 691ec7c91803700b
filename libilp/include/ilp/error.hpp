// The one exception type libilp throws. It carries where the problem is (file, line, field)
// so that a user can fix the input without reading our code.
#pragma once
#include "ilp/export.hpp"
#include <stdexcept>
#include <string>

namespace ilp {

class ILP_API Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(printable(message)) {}
    // Formats "file:line: message" (line omitted when 0, file omitted when empty).
    Error(const std::string& file, int line, const std::string& message)
        : std::runtime_error(format(file, line, message)), file_(file), line_(line) {}

    const std::string& file() const noexcept { return file_; }
    int line() const noexcept { return line_; }

private:
    static std::string format(const std::string& file, int line, const std::string& message) {
        std::string s;
        if (!file.empty()) s += file;
        if (line > 0) s += ":" + std::to_string(line);
        if (!s.empty()) s += ": ";
        return printable(s + message);
    }
    // A NUL or other control byte from an input (a group name, a file name) would cut or garble
    // the message where it is printed as C text: such bytes are shown as \xNN. Line breaks and
    // tabs stay (some messages are lists).
    static std::string printable(const std::string& text) {
        static const char hex[] = "0123456789ABCDEF";
        std::string out;
        out.reserve(text.size());
        for (char c : text) {
            const auto u = static_cast<unsigned char>(c);
            if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7F) {
                out += "\\x";
                out += hex[u >> 4];
                out += hex[u & 15];
            } else {
                out += c;
            }
        }
        return out;
    }
    std::string file_;
    int line_ = 0;
};

// Thrown when a cooperative cancellation request (see progress.hpp) stops a long stage.
class ILP_API Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace ilp
