// SplitMix64 (Steele, Lea & Flood 2014): the one 64-bit mixing step behind the project's random
// numbers (the sensor and candidate sampling, the solver's searches, the path tracer's seeds).
// Integer arithmetic only, so a seed gives the same bits on every platform and standard library
// (std:: distributions are implementation-defined). Header-only: libilp's code and the plugins,
// which link nothing of libilp, include the same definition.
//
//   splitmix64(x)       the output for state x: mixes x + 0x9E3779B97F4A7C15;
//   a generator's next() advances its state by 0x9E3779B97F4A7C15 and returns splitmix64 of the
//   state before the step (the sequence of the reference implementation).
#pragma once
#include <cstdint>

namespace ilp {

constexpr uint64_t kSplitmix64Increment = 0x9E3779B97F4A7C15ull;

constexpr uint64_t splitmix64(uint64_t x) {
    x += kSplitmix64Increment;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

}  // namespace ilp
