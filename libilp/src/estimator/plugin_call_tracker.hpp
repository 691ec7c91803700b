// Which plugin call is running, for the isolated conformance check: its child process points
// the tracker at memory shared with the parent, so that when the child dies of a signal or is
// killed for taking too long, the parent can say "in estimate()". Without a buffer (every
// ordinary run) noting a call costs one branch.
#pragma once
#include <cstddef>

namespace ilp::estimator {

void track_plugin_calls(char* shared_buffer, size_t size);
void note_plugin_call(const char* call);

}  // namespace ilp::estimator
