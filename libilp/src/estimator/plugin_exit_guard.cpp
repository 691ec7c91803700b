#include "estimator/plugin_exit_guard.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <unistd.h>

namespace ilp::detail {

namespace {

std::atomic<int> g_active{0};
char g_path[4096];

void on_exit() {
    if (g_active.load() == 0) return;
    const char* a = "error: plugin ";
    const char* b = " called exit() while it was being loaded; a plugin must never end the program\n";
    (void)!::write(2, a, std::strlen(a));
    (void)!::write(2, g_path, std::strlen(g_path));
    (void)!::write(2, b, std::strlen(b));
    ::_exit(1);
}

}  // namespace

PluginExitGuard::PluginExitGuard(const std::string& plugin_path) {
    static std::once_flag once;
    std::call_once(once, [] { std::atexit(&on_exit); });
    std::strncpy(g_path, plugin_path.c_str(), sizeof g_path - 1);
    g_path[sizeof g_path - 1] = '\0';
    g_active.fetch_add(1);
}

PluginExitGuard::~PluginExitGuard() { g_active.fetch_sub(1); }

}  // namespace ilp::detail
