// One number as text in a printf format ("%g", "%.4g lx", "%.1f %%"): the messages, reports and
// records of several stages format single numbers this way.
#pragma once
#include <cstdio>
#include <string>

namespace ilp::core {

inline std::string printf_number(const char* format, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

}  // namespace ilp::core
