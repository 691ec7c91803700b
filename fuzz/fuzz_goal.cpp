// Goal::parse on arbitrary bytes: it must return a goal or throw ilp::Error, never crash, hang
// or throw anything else. A goal it accepts must satisfy the invariants the rest of the pipeline
// relies on (finite non-negative targets, positive weights, counts in range).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ilp/error.hpp"
#include "ilp/goal.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const ilp::Goal g = ilp::Goal::parse(text, "fuzz.json");
        if (g.regions.empty()) std::abort();
        if (g.sensor_count < 1 || g.sensor_count > 10000000) std::abort();
        if (!(g.offset >= 0) || !std::isfinite(g.offset)) std::abort();
        for (const auto& r : g.regions) {
            for (int c = 0; c < 3; ++c)
                if (!(r.target[c] >= 0) || !std::isfinite(r.target[c])) std::abort();
            if (!(r.weight > 0) || !std::isfinite(r.weight)) std::abort();
            if (r.sensors == 0 || r.sensors > 10000000) std::abort();
        }
        for (const auto& l : g.lights)
            for (int c = 0; c < 3; ++c)
                if (!(l.flux[c] >= 0) || !std::isfinite(l.flux[c]) || !std::isfinite(l.position[c])) std::abort();
    } catch (const ilp::Error&) {
        // the expected outcome for bad input
    }
    return 0;
}
