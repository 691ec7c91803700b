#include "estimator/plugin_exit_guard.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <unistd.h>

namespace ilp::estimator {

namespace {

std::atomic<int> g_active{0};
char g_path[4096];
char g_call[64];

void on_exit() {
    if (g_active.load() == 0) return;
    const char* a = "error: plugin ";
    const char* b = " called exit() ";
    const char* c = "; a plugin must never end the program\n";
    (void)!::write(2, a, std::strlen(a));
    (void)!::write(2, g_path, std::strlen(g_path));
    (void)!::write(2, b, std::strlen(b));
    (void)!::write(2, g_call, std::strlen(g_call));
    (void)!::write(2, c, std::strlen(c));
    ::_exit(1);
}

void copy(char* to, size_t size, const char* from) {
    const size_t n = std::min(size - 1, std::strlen(from));
    std::memcpy(to, from, n);
    to[n] = '\0';
}

}  // namespace

PluginExitGuard::PluginExitGuard(const std::string& plugin_path, const char* call) {
    static std::once_flag once;
    std::call_once(once, [] { std::atexit(&on_exit); });
    copy(g_path, sizeof g_path, plugin_path.c_str());
    copy(g_call, sizeof g_call, call);
    g_active.fetch_add(1);
}

PluginExitGuard::~PluginExitGuard() { g_active.fetch_sub(1); }

}  // namespace ilp::estimator
