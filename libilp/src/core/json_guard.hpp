// A linear pre-scan of JSON text, before nlohmann builds a document from it: refuses nesting
// deeper than a limit (a recursive consumer of a 200,000-level document would overflow its
// stack) and duplicate keys in one object (nlohmann keeps the last, so `"target": 300,
// "target": 0` would silently change a design). Both errors name the line; the duplicate also
// names its JSON path and the line of the first occurrence. Text that is not JSON is left to the
// parser, which reports it with a position.
#pragma once
#include <string>

namespace ilp::core {

constexpr int kMaxJsonDepth = 64;

void check_json_structure(const std::string& text, const std::string& source, int max_depth = kMaxJsonDepth);

}  // namespace ilp::core
