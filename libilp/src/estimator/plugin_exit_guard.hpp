// A plugin that calls exit() while ilp runs its code (a constructor that dlopen runs, its entry
// point, describe(), any call of an instance) ended the program with the plugin's own status:
// `ilp estimators` printed nothing and exited 0. While a guard lives, such an exit() becomes
// status 1 with a message naming the plugin file and the call. (_exit() and signals cannot be caught this way; plugins are trusted
// code, see docs/plugin-abi.md.)
#pragma once
#include <string>

namespace ilp::estimator {

class PluginExitGuard {
public:
    PluginExitGuard(const std::string& plugin_path, const char* call);
    ~PluginExitGuard();
    PluginExitGuard(const PluginExitGuard&) = delete;
    PluginExitGuard& operator=(const PluginExitGuard&) = delete;
};

}  // namespace ilp::estimator
