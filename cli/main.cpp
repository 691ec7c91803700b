// `ilp`: dispatches to a subcommand. Exit status: 0 success, 1 ilp::Error (or out of memory), 2 usage
// error.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include <boost/program_options/errors.hpp>

#include "command.hpp"
#include "ilp/error.hpp"
#include "ilp/version.hpp"

namespace ilp::cli {

static std::vector<Command>& registry() {
    static std::vector<Command> list;
    return list;
}

bool register_command(const Command& command) {
    registry().push_back(command);
    return true;
}

const std::vector<Command>& commands() {
    auto& list = registry();
    std::sort(list.begin(), list.end(),
              [](const Command& a, const Command& b) { return std::string(a.name) < b.name; });
    return list;
}

static void print_usage(std::ostream& out) {
    out << "ilp " ILP_VERSION_STRING " - inverse lighting design by coverage optimisation\n\n"
           "usage: ilp <command> [options]     (ilp <command> --help for its options)\n\n"
           "commands:\n";
    for (const auto& c : commands()) {
        std::string name = c.name;
        name.resize(std::max<size_t>(name.size() + 2, 16), ' ');
        out << "  " << name << c.summary << "\n";
    }
}

}  // namespace ilp::cli

int main(int argc, char** argv) {
    using namespace ilp::cli;
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        print_usage(std::cerr);
        return 2;
    }
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        print_usage(std::cout);
        return 0;
    }
    if (args[0] == "--version") {
        std::cout << "ilp " ILP_VERSION_STRING "\n";
        return 0;
    }
    for (const auto& c : commands()) {
        if (args[0] != c.name) continue;
        std::vector<std::string> rest(args.begin() + 1, args.end());
        try {
            return c.run(rest);
        } catch (const UsageError& e) {
            std::cerr << "ilp " << c.name << ": " << e.what() << "\n(see: ilp " << c.name
                      << " --help)\n";
            return 2;
        } catch (const boost::program_options::error& e) {
            std::cerr << "ilp " << c.name << ": " << e.what() << "\n(see: ilp " << c.name
                      << " --help)\n";
            return 2;
        } catch (const ilp::Cancelled&) {
            std::cerr << "ilp " << c.name << ": cancelled\n";
            return 130;
        } catch (const ilp::Error& e) {
            std::cerr << "ilp " << c.name << ": error: " << e.what() << "\n";
            return 1;
        } catch (const std::bad_alloc&) {
            // Not a bug: the inputs asked for more memory than the machine (or its limits) has.
            std::cerr << "ilp " << c.name << ": error: out of memory: the scene, goal and options ask for more "
                                              "than this machine allows (fewer sensors or candidates, a smaller "
                                              "picture, or a lower --memory-budget help)\n";
            return 1;
        } catch (const std::exception& e) {
            std::cerr << "ilp " << c.name << ": internal error: " << e.what() << "\n";
            return 3;
        }
    }
    std::cerr << "ilp: unknown command '" << args[0] << "'\n\n";
    print_usage(std::cerr);
    return 2;
}
