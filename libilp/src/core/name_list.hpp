// Lists of names in error messages: real scenes have hundreds of groups, so the list is cut,
// and the names closest to the one asked for come first (a typo's fix is usually among them).
#pragma once
#include <string>
#include <vector>

namespace ilp {
namespace core {

size_t edit_distance(const std::string& a, const std::string& b);

// "'ceiling', 'floor', 'wall'" or, for 412 names, "<closest 25>, ... (387 more)".
std::string name_list(const std::vector<std::string>& names, const std::string& asked,
                      size_t max_shown = 25);

}  // namespace core
}  // namespace ilp
