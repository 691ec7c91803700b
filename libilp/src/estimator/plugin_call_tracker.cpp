#include "estimator/plugin_call_tracker.hpp"

#include <cstring>

namespace ilp::estimator {

namespace {
char* g_buffer = nullptr;
size_t g_size = 0;
}  // namespace

void track_plugin_calls(char* shared_buffer, size_t size) {
    g_buffer = shared_buffer;
    g_size = size;
}

void note_plugin_call(const char* call) {
    if (!g_buffer || g_size == 0) return;
    std::strncpy(g_buffer, call, g_size - 1);
    g_buffer[g_size - 1] = '\0';
}

}  // namespace ilp::estimator
