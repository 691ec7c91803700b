// Progress reporting and cooperative cancellation for long stages.
#pragma once
#include "ilp/export.hpp"
#include <atomic>
#include <functional>
#include <string>

namespace ilp {

// Called with a stage name and a fraction in [0, 1]. Return false to request cancellation.
using ProgressCallback = std::function<bool(const std::string& stage, double fraction)>;

// A cancellation flag that a host may set from any thread; long stages poll it at least
// every ~100 ms and throw ilp::Cancelled.
class ILP_API CancelToken {
public:
    void cancel() noexcept { flag_.store(true, std::memory_order_relaxed); }
    bool cancelled() const noexcept { return flag_.load(std::memory_order_relaxed); }

private:
    std::atomic<bool> flag_{false};
};

// What a long stage receives: either may be empty.
struct ILP_API Progress {
    ProgressCallback callback;
    const CancelToken* cancel = nullptr;
    // Lines an estimator plugin writes to the host's log during a long call (ilp_host_callbacks
    // in plugin_abi.h), prefixed with the estimator's name; libilp serialises the calls. Empty:
    // such lines are dropped.
    std::function<void(const std::string& line)> log;

    // Reports and polls; throws ilp::Cancelled when cancellation was requested.
    void report(const std::string& stage, double fraction) const;
    void check() const;
};

}  // namespace ilp
