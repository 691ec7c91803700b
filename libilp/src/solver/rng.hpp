// The solver's own random numbers: splitmix64, so that a seed gives the same design on every
// platform and standard library (std distributions are implementation-defined).
#pragma once
#include <cstdint>

#include "ilp/splitmix64.hpp"

namespace ilp::solver {

class Rng {
public:
    explicit Rng(uint64_t seed) : state_(seed) {}
    uint64_t next() {
        const uint64_t z = splitmix64(state_);
        state_ += kSplitmix64Increment;
        return z;
    }
    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
    // Uniform integer in [0, n); n > 0. The slight modulo bias is irrelevant at these sizes.
    uint64_t below(uint64_t n) { return next() % n; }

private:
    uint64_t state_;
};

}  // namespace ilp::solver
