#include "solver/parallel.hpp"

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace ilp::solver {

unsigned resolve_threads(unsigned requested) {
    if (requested > 0) return requested;
    unsigned hw = std::thread::hardware_concurrency();
    return hw > 0 ? hw : 1;
}

void parallel_for(size_t n, unsigned threads,
                  const std::function<void(size_t, size_t, unsigned)>& body) {
    if (n == 0) return;
    // Tiny ranges are not worth a thread start (~20 us).
    unsigned t = static_cast<unsigned>(std::min<size_t>(std::max(1u, threads), (n + 63) / 64));
    if (t <= 1) {
        body(0, n, 0);
        return;
    }
    std::vector<std::exception_ptr> errors(t);
    std::vector<std::thread> pool;
    pool.reserve(t - 1);
    auto run = [&](unsigned w) {
        size_t begin = n * w / t, end = n * (w + 1) / t;
        try {
            body(begin, end, w);
        } catch (...) {
            errors[w] = std::current_exception();
        }
    };
    for (unsigned w = 1; w < t; ++w) pool.emplace_back(run, w);
    run(0);
    for (auto& th : pool) th.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace ilp::solver
