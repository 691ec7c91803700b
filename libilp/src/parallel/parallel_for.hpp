// libilp's parallel loops over an index range, in two forms that share one way of starting
// workers and handing back the first exception on the caller's thread:
//   - parallel_chunks: chunks handed out from an atomic counter (uneven work per index);
//   - parallel_partition: one contiguous slice per worker, with the worker's index (per-worker
//     scratch, reductions in index order afterwards).
// Each index is computed with the same arithmetic whichever worker takes it, so results never
// depend on the thread count (the callers rely on that for determinism).
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>

namespace ilp::parallel {

// Workers to use: `requested`, or the hardware concurrency (at least 1, at most 64) when 0.
unsigned resolve_threads(unsigned requested);

// Runs work(worker) for worker = 0 .. workers-1, worker 0 on the caller's thread, the others on
// threads started here; joins them all and rethrows the exception of the lowest-numbered worker
// that threw. When a worker throws, `stop` (if given) is set so the others can stop early.
void run_workers(unsigned workers, const std::function<void(unsigned worker)>& work,
                 std::atomic<bool>* stop = nullptr);

// Calls body(begin, end) on disjoint chunks of at most `chunk` indices covering [0, count).
template <class Body>
void parallel_chunks(size_t count, size_t chunk, Body body, unsigned threads = resolve_threads(0)) {
    if (count == 0) return;
    chunk = std::max<size_t>(1, chunk);
    const size_t chunks = (count + chunk - 1) / chunk;
    const unsigned workers = unsigned(std::min<size_t>(std::max(1u, threads), chunks));
    if (workers <= 1) {
        body(size_t(0), count);
        return;
    }
    std::atomic<size_t> next{0};
    std::atomic<bool> stop{false};
    run_workers(
        workers,
        [&](unsigned) {
            while (!stop.load(std::memory_order_relaxed)) {
                const size_t c = next.fetch_add(1);
                if (c >= chunks) return;
                body(c * chunk, std::min(count, (c + 1) * chunk));
            }
        },
        &stop);
}

// Calls body(begin, end, worker) on up to `threads` contiguous slices of [0, n) (fewer for small
// n: a thread start costs ~20 us, so each slice gets at least 64 indices).
void parallel_partition(size_t n, unsigned threads,
                        const std::function<void(size_t begin, size_t end, unsigned worker)>& body);

}  // namespace ilp::parallel
