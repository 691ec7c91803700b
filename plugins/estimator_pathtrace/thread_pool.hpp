// A persistent worker pool: refinement calls estimate() thousands of times with one light, where
// starting threads per call would cost more than the rays. Items are handed out one at a time, so
// the schedule varies between runs but what item i computes never depends on it.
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

namespace ilp::pathtrace {

class ThreadPool {
public:
    using Body = std::function<void(size_t item, unsigned worker)>;

    explicit ThreadPool(unsigned threads) : threads_(threads ? threads : 1) {
        for (unsigned w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { work(w); });
    }
    ~ThreadPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (auto& t : workers_) t.join();
    }
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    unsigned size() const { return threads_; }

    // Runs body(i, worker) for every i in [0, count), worker in [0, size()). Rethrows the first
    // exception after every worker has stopped.
    void run(size_t count, const Body& body) {
        failure_ = nullptr;
        failed_.store(false);
        if (workers_.empty() || count <= 1) {
            try {
                for (size_t i = 0; i < count; ++i) body(i, 0);
            } catch (...) {
                failure_ = std::current_exception();
            }
        } else {
            {
                std::lock_guard<std::mutex> lock(mutex_);
                job_ = &body;
                count_ = count;
                next_.store(0, std::memory_order_relaxed);
                busy_ = workers_.size();
                ++generation_;
            }
            wake_.notify_all();
            drain(body, count, 0);
            std::unique_lock<std::mutex> lock(mutex_);
            done_.wait(lock, [this] { return busy_ == 0; });
            job_ = nullptr;
        }
        if (failure_) std::rethrow_exception(failure_);
    }

private:
    void drain(const Body& body, size_t count, unsigned worker) {
        try {
            for (size_t i; !failed_.load(std::memory_order_relaxed) &&
                           (i = next_.fetch_add(1, std::memory_order_relaxed)) < count;)
                body(i, worker);
        } catch (...) {
            std::lock_guard<std::mutex> lock(failure_mutex_);
            if (!failed_.exchange(true)) failure_ = std::current_exception();
        }
    }
    void work(unsigned worker) {
        uint64_t seen = 0;
        for (;;) {
            const Body* body;
            size_t count;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
                if (stop_) return;
                seen = generation_;
                body = job_;
                count = count_;
            }
            drain(*body, count, worker);
            std::lock_guard<std::mutex> lock(mutex_);
            if (--busy_ == 0) done_.notify_one();
        }
    }

    unsigned threads_;
    std::vector<std::thread> workers_;
    std::mutex mutex_, failure_mutex_;
    std::condition_variable wake_, done_;
    const Body* job_ = nullptr;
    size_t count_ = 0;
    std::atomic<size_t> next_{0};
    size_t busy_ = 0;
    uint64_t generation_ = 0;
    bool stop_ = false;
    std::exception_ptr failure_;
    std::atomic<bool> failed_{false};
};

}  // namespace ilp::pathtrace
