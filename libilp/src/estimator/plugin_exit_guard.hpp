// A plugin that calls exit() while ilp runs its code (a constructor that dlopen runs, its entry
// point, describe()) ended the program with the plugin's own status: `ilp estimators` printed
// nothing and exited 0. While a guard lives, such an exit() becomes status 1 with a message
// naming the plugin file. (_exit() and signals cannot be caught this way; plugins are trusted
// code, see docs/plugin-abi.md.)
#pragma once
#include <string>

namespace ilp::detail {

class PluginExitGuard {
public:
    explicit PluginExitGuard(const std::string& plugin_path);
    ~PluginExitGuard();
    PluginExitGuard(const PluginExitGuard&) = delete;
    PluginExitGuard& operator=(const PluginExitGuard&) = delete;
};

}  // namespace ilp::detail
