// Whole-number options that must not be negative. Boost's own conversion to an unsigned type
// accepts "-1" and wraps it to 2^64 - 1 (a `--lights -1` ran 153 s, then reported
// 18446744073709551615 lights); a Count refuses a sign, a fraction or anything past `T`'s range
// as a usage error naming the option.
#pragma once
#include <cctype>
#include <limits>
#include <string>
#include <vector>

#include <boost/any.hpp>
#include <boost/program_options.hpp>

namespace ilp::cli {

template <class T>
struct Count {
    T value{};
};

template <class T>
void validate(boost::any& v, const std::vector<std::string>& values, Count<T>*, int) {
    namespace po = boost::program_options;
    po::validators::check_first_occurrence(v);
    const std::string& s = po::validators::get_single_string(values);
    bool ok = !s.empty() && s.size() <= 20;
    unsigned long long n = 0;
    for (char c : s) {
        if (!ok) break;
        if (!std::isdigit(static_cast<unsigned char>(c))) {
            ok = false;
            break;
        }
        const unsigned d = unsigned(c - '0');
        if (n > (std::numeric_limits<unsigned long long>::max() - d) / 10) ok = false;
        n = n * 10 + d;
    }
    if (!ok || n > static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
        po::validation_error e(po::validation_error::invalid_option_value);
        e.m_error_template = "the argument ('%value%') for option '%canonical_option%' must be a whole number >= 0";
        e.set_substitute("value", s);
        throw e;
    }
    v = boost::any(Count<T>{static_cast<T>(n)});
}

}  // namespace ilp::cli
