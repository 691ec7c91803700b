// String helpers shared by the unit tests: one definition, so that the test files stay free to
// be merged into one translation unit (unity build, cmake/IlpUnity.cmake).
#pragma once
#include <string>

namespace ilp_test_strings {

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace ilp_test_strings
