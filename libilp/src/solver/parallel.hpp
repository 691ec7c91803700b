// Static-partition parallel loops. Each index is always computed by exactly one worker with the
// same arithmetic, so results never depend on the thread count; reductions happen afterwards in
// index order on the caller's thread.
#pragma once
#include <cstddef>
#include <functional>

namespace ilp::solver {

// Threads the solver may use: `requested`, or the hardware concurrency when 0.
unsigned resolve_threads(unsigned requested);

// Calls body(begin, end, worker) on `threads` contiguous chunks of [0, n). Exceptions from a
// worker are rethrown on the caller's thread.
void parallel_for(size_t n, unsigned threads,
                  const std::function<void(size_t begin, size_t end, unsigned worker)>& body);

}  // namespace ilp::solver
