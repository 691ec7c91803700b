// nlohmann::json keeps no source positions, yet a user fixing a goal file wants the line of the
// offending field. This re-reads the (already validated) text and maps each JSON path, written
// as in our messages ("regions[2].target"), to the line where that member or element starts.
#pragma once
#include <map>
#include <string>

namespace ilp {
namespace core {

std::map<std::string, int> json_lines(const std::string& text);

}  // namespace core
}  // namespace ilp
