// libilp's random numbers: SplitMix64 (Steele, Lea & Flood 2014; ilp/splitmix64.hpp, the same
// generator the plugins use). std:: distributions are implementation-defined, so a seed would
// give other sensors and designs with libstdc++ and libc++; these give the same bits everywhere.
#pragma once
#include <cstdint>

#include "ilp/splitmix64.hpp"

namespace ilp::random {

class Random {
public:
    explicit Random(uint64_t seed = 0) : state_(seed) {}
    uint64_t next() {
        const uint64_t z = splitmix64(state_);
        state_ += kSplitmix64Increment;
        return z;
    }
    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
    // Uniform in [0, 1) as a float: the top 24 bits, so every value is exactly representable.
    float uniform_float() { return float(next() >> 40) * (1.0f / 16777216.0f); }
    // Uniform integer in [0, n) (0 when n == 0); the modulo bias is negligible for n << 2^64.
    uint64_t below(uint64_t n) { return n ? next() % n : 0; }

private:
    uint64_t state_;
};

// Independent streams for independent purposes (region i, candidate j, ...): hash the seed and
// the stream id so that adding a region does not shift the sensors of the others.
inline uint64_t stream_seed(uint64_t seed, uint64_t stream) {
    Random r(seed ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull));
    return r.next();
}

}  // namespace ilp::random
