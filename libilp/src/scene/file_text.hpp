// Reads a whole file into memory, with an ilp::Error naming it when that fails.
#pragma once
#include <string>

namespace ilp::scene {

std::string read_file_text(const std::string& path);
bool is_readable_file(const std::string& path);

}  // namespace ilp::scene
