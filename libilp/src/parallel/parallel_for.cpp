#include "parallel/parallel_for.hpp"

#include <exception>
#include <thread>
#include <vector>

namespace ilp::parallel {

unsigned resolve_threads(unsigned requested) {
    if (requested > 0) return requested;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw == 0 ? 1 : std::min(hw, 64u);
}

void run_workers(unsigned workers, const std::function<void(unsigned)>& work, std::atomic<bool>* stop) {
    workers = std::max(1u, workers);
    std::vector<std::exception_ptr> errors(workers);
    auto run = [&](unsigned w) {
        try {
            work(w);
        } catch (...) {
            errors[w] = std::current_exception();
            if (stop) stop->store(true);
        }
    };
    std::vector<std::thread> threads;
    threads.reserve(workers - 1);
    try {
        for (unsigned w = 1; w < workers; ++w) threads.emplace_back(run, w);
    } catch (...) {
        // A thread could not start: stop the started ones and fail on the caller's thread.
        if (stop) stop->store(true);
        for (std::thread& t : threads) t.join();
        throw;
    }
    run(0);
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

void parallel_partition(size_t n, unsigned threads, const std::function<void(size_t, size_t, unsigned)>& body) {
    if (n == 0) return;
    const unsigned t = static_cast<unsigned>(std::min<size_t>(std::max(1u, threads), (n + 63) / 64));
    if (t <= 1) {
        body(0, n, 0);
        return;
    }
    run_workers(t, [&](unsigned w) { body(n * w / t, n * (w + 1) / t, w); });
}

}  // namespace ilp::parallel
