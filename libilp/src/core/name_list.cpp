#include "core/name_list.hpp"

#include <algorithm>
#include <numeric>

namespace ilp {
namespace core {

size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    std::iota(row.begin(), row.end(), size_t(0));
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::string name_list(const std::vector<std::string>& names, const std::string& asked,
                      size_t max_shown) {
    std::vector<std::string> shown = names;
    if (shown.size() > max_shown) {
        std::stable_sort(shown.begin(), shown.end(), [&](const std::string& x, const std::string& y) {
            return edit_distance(x, asked) < edit_distance(y, asked);
        });
        shown.resize(max_shown);
    }
    std::string s;
    for (size_t i = 0; i < shown.size(); ++i) s += (i ? ", " : "") + std::string("'") + shown[i] + "'";
    if (names.size() > shown.size()) s += ", ... (" + std::to_string(names.size() - shown.size()) + " more)";
    return s;
}

}  // namespace core
}  // namespace ilp
