// Long stages (contributions, solve, render) run on a worker thread while the calling thread,
// with the GIL released between polls, hands progress to Python, watches Ctrl-C and a cancel
// event, and forwards a stop request to the library's CancelToken (polled every ~100 ms).
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "bindings.hpp"

namespace ilp::python {

namespace {

struct Shared {
    std::mutex mutex;
    std::condition_variable wake;
    std::deque<std::pair<std::string, double>> events;  // consecutive events of one stage coalesce
    bool done = false;
    std::exception_ptr error;
};

}  // namespace

void run_cancellable(const std::function<void(const Progress&)>& work, const py::object& callback,
                     const py::object& cancel) {
    auto shared = std::make_shared<Shared>();
    auto token = std::make_shared<CancelToken>();
    Progress progress;
    progress.cancel = token.get();
    if (!callback.is_none()) {
        progress.callback = [shared](const std::string& stage, double fraction) {
            std::lock_guard<std::mutex> lock(shared->mutex);
            if (!shared->events.empty() && shared->events.back().first == stage)
                shared->events.back().second = fraction;
            else
                shared->events.emplace_back(stage, fraction);
            return true;  // the token carries the answer
        };
    }
    std::thread worker([shared, work, progress] {
        try {
            work(progress);
        } catch (...) {
            std::lock_guard<std::mutex> lock(shared->mutex);
            shared->error = std::current_exception();
        }
        std::lock_guard<std::mutex> lock(shared->mutex);
        shared->done = true;
        shared->wake.notify_all();
    });

    // What stopped the run from this side: a Python exception to re-raise, or a plain cancel.
    std::optional<py::error_already_set> pending;
    std::exception_ptr own_error;
    bool stop_requested = false;
    auto request_stop = [&] {
        stop_requested = true;
        token->cancel();
    };
    for (;;) {
        bool finished = false;
        std::deque<std::pair<std::string, double>> events;
        {
            py::gil_scoped_release release;
            std::unique_lock<std::mutex> lock(shared->mutex);
            shared->wake.wait_for(lock, std::chrono::milliseconds(50), [&] { return shared->done; });
            finished = shared->done;
            events.swap(shared->events);
        }
        if (!stop_requested) {
            try {
                for (const auto& [stage, fraction] : events) {
                    py::object answer = callback(stage, fraction);
                    int truth = answer.is_none() ? 1 : PyObject_IsTrue(answer.ptr());
                    if (truth < 0) throw py::error_already_set();
                    if (truth == 0) {
                        request_stop();
                        break;
                    }
                }
                if (!stop_requested && !cancel.is_none() && cancel.attr("is_set")().cast<bool>()) request_stop();
                if (!stop_requested && PyErr_CheckSignals() != 0) throw py::error_already_set();
            } catch (py::error_already_set& e) {
                // Ctrl-C or the callback's own exception: stop the run, raise it once it has stopped.
                // (error_already_set took the exception out of the interpreter's state.)
                pending = e;
                request_stop();
            } catch (...) {
                // Anything else from this side (a failed conversion): stop, then raise it. The
                // worker must be joined before anything leaves this function.
                own_error = std::current_exception();
                request_stop();
            }
        }
        if (finished) break;
    }
    {
        py::gil_scoped_release release;
        worker.join();
    }
    if (pending) throw *pending;
    if (own_error) std::rethrow_exception(own_error);
    if (shared->error) std::rethrow_exception(shared->error);
    if (stop_requested) throw Cancelled();  // the run finished before it saw the request
}

}  // namespace ilp::python
