// What the registry checks of a plugin file before dlopen sees it. dlopen maps the file and
// trusts its headers: a truncated library dies with SIGBUS inside the loader, a FIFO blocks it
// forever. A plain file whose ELF header says "shared object for this machine" and whose
// program and section headers, and every loaded segment, lie inside the file passes; anything
// else gets the reason a user needs.
#pragma once
#include <string>

namespace ilp::estimator {

// Empty when the file may be given to dlopen; otherwise why not.
std::string plugin_file_problem(const std::string& path);

}  // namespace ilp::estimator
