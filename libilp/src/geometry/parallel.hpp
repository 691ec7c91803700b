// A minimal parallel-for over an index range. Work is handed out in chunks from an atomic
// counter; each index's result must depend only on the index, so the output is the same for any
// thread count (the callers rely on that for determinism).
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ilp {
namespace geometry {

inline unsigned worker_count() {
    unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : std::min(n, 64u);
}

// Calls body(begin, end) on disjoint chunks covering [0, count).
template <class Body>
void parallel_for(size_t count, size_t chunk, Body body, unsigned threads = worker_count()) {
    if (count == 0) return;
    chunk = std::max<size_t>(1, chunk);
    size_t chunks = (count + chunk - 1) / chunk;
    threads = unsigned(std::min<size_t>(threads, chunks));
    if (threads <= 1) {
        body(size_t(0), count);
        return;
    }
    std::atomic<size_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&] {
        for (;;) {
            size_t c = next.fetch_add(1);
            if (c >= chunks) return;
            try {
                body(c * chunk, std::min(count, (c + 1) * chunk));
            } catch (...) {
                std::lock_guard<std::mutex> lock(failure_mutex);
                if (!failure) failure = std::current_exception();
                next.store(chunks);
            }
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace geometry
}  // namespace ilp
