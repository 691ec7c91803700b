// The plugin SDK's worker pool: persistent threads for a plugin's estimate() calls. The solver's
// refinement calls estimate() thousands of times with small blocks, where starting threads per
// call would cost more than the rays, so a plugin keeps one pool per instance.
//
//   ilp::plugin::ThreadPool pool(threads);        // threads - 1 workers plus the caller
//   pool.run(items, [&](size_t item, unsigned worker) { ... }, ilp::plugin::Host(args));
//
// run() hands the items out one at a time, to the workers and the calling thread, each item
// exactly once; `worker` (0 .. size() - 1) indexes per-thread scratch. The schedule varies
// between runs, so an item's result must depend on the item alone (that keeps results
// independent of the thread count). The first exception thrown by an item stops the hand-out
// and is rethrown from run() once every worker has stopped; with a Host, every item first asks
// host.cancelled() and a cancellation becomes the Failure that returns ILP_STATUS_CANCELLED.
//
// One run() at a time per pool (the host calls an instance from one thread at a time).
// Header-only, like the rest of the SDK.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "ilp/plugin.hpp"

namespace ilp::plugin {

class ThreadPool {
public:
    using Body = std::function<void(size_t item, unsigned worker)>;

    // `threads` threads in all (0 counts as 1): threads - 1 workers plus the thread calling run().
    // A thread that cannot be started (std::system_error) stops and joins those already
    // running before the error leaves the constructor (a joinable std::thread destroyed would
    // call std::terminate).
    explicit ThreadPool(unsigned threads) : threads_(threads ? threads : 1) {
        try {
            workers_.reserve(threads_ - 1);
            for (unsigned w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { work(w); });
        } catch (...) {
            stop_workers();
            throw;
        }
    }
    ~ThreadPool() { stop_workers(); }
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    unsigned size() const { return threads_; }

    // body(i, worker) for every i in [0, count) on the pool and the calling thread.
    void run(size_t count, const Body& body, const Host& host = Host()) {
        if (workers_.empty() || count <= 1) return run_here(count, body, host);
        failure_ = nullptr;
        failed_.store(false);
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &body;
            host_ = &host;
            count_ = count;
            next_.store(0, std::memory_order_relaxed);
            busy_ = workers_.size();
            ++generation_;
        }
        wake_.notify_all();
        drain(body, host, count, 0);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return busy_ == 0; });
        job_ = nullptr;
        host_ = nullptr;
        if (failure_) std::rethrow_exception(failure_);
    }

    // The same contract on the calling thread alone (worker 0): for calls too small to be worth
    // waking the workers.
    static void run_here(size_t count, const Body& body, const Host& host = Host()) {
        for (size_t i = 0; i < count; ++i) {
            host.check_cancelled();
            body(i, 0);
        }
    }

private:
    void stop_workers() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (auto& t : workers_)
            if (t.joinable()) t.join();
    }

    void drain(const Body& body, const Host& host, size_t count, unsigned worker) {
        try {
            for (size_t i; !failed_.load(std::memory_order_relaxed) &&
                           (i = next_.fetch_add(1, std::memory_order_relaxed)) < count;) {
                host.check_cancelled();
                body(i, worker);
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(failure_mutex_);
            if (!failed_.exchange(true)) failure_ = std::current_exception();
        }
    }
    void work(unsigned worker) {
        uint64_t seen = 0;
        for (;;) {
            const Body* body;
            const Host* host;
            size_t count;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
                if (stop_) return;
                seen = generation_;
                body = job_;
                host = host_;
                count = count_;
            }
            drain(*body, *host, count, worker);
            std::lock_guard<std::mutex> lock(mutex_);
            if (--busy_ == 0) done_.notify_one();
        }
    }

    unsigned threads_;
    std::vector<std::thread> workers_;
    std::mutex mutex_, failure_mutex_;
    std::condition_variable wake_, done_;
    const Body* job_ = nullptr;
    const Host* host_ = nullptr;
    size_t count_ = 0;
    std::atomic<size_t> next_{0};
    size_t busy_ = 0;
    uint64_t generation_ = 0;
    bool stop_ = false;
    std::exception_ptr failure_;
    std::atomic<bool> failed_{false};
};

}  // namespace ilp::plugin
