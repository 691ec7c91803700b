// Running the `ilp` program under test (ILP_CLI_PATH) from a test, and reading what it wrote.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

// ILP_CLI_PATH: from the generated ilp_test_paths.hpp, which the test build force-includes.

namespace ilp::test {

// `ilp <args>` with stdout to `out` and stderr to `err` (the same file when equal); the exit
// status, or -1 when the program did not exit normally (a signal).
inline int run_ilp(const std::string& args, const std::string& out, const std::string& err) {
    const std::string cmd = std::string(ILP_CLI_PATH) + " " + args + " > " + out + (err == out ? " 2>&1" : " 2> " + err);
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A whole file as text ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace ilp::test
