// The subcommand registry: each cli/<name>.cpp registers itself with ILP_CLI_COMMAND, so that
// main.cpp never changes when a subcommand is added.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace ilp::cli {

using CommandFn = int (*)(const std::vector<std::string>& args);

struct Command {
    const char* name;
    const char* summary;
    CommandFn run;
};

// Misuse of the command line: main() prints it with a hint and exits with status 2.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

bool register_command(const Command& command);
const std::vector<Command>& commands();

}  // namespace ilp::cli

#define ILP_CLI_COMMAND(NAME, SUMMARY, FN) \
    static const bool ilp_cli_registered_##FN = ::ilp::cli::register_command({NAME, SUMMARY, &FN})
