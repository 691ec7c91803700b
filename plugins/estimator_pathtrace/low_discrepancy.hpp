// Low-discrepancy numbers for a gather path's first bounce: the first two dimensions of the Sobol
// sequence (a (0,2)-sequence in base 2: every prefix of 2^m points puts one point in each of the
// 2^m elementary intervals of any shape), randomised by a nested uniform (Owen) scramble. The
// scramble flips each binary digit by a hash of the digits above it, so every scrambled point is
// uniform on [0, 1)^2 (the estimator stays unbiased) while the stratification survives (a
// sensor's N first-bounce directions cover the cosine-weighted hemisphere evenly). The scramble
// seed is per sensor, so the sensors' point sets are independent of each other.
#pragma once
#include <cstdint>

#include "sampling.hpp"

namespace ilp::pathtrace {

// The point's first coordinate: the index's bits mirrored about the binary point (van der Corput).
inline uint32_t sobol_dimension0(uint32_t index) {
    uint32_t x = index;
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00FF00FFu) << 8) | ((x & 0xFF00FF00u) >> 8);
    x = ((x & 0x0F0F0F0Fu) << 4) | ((x & 0xF0F0F0F0u) >> 4);
    x = ((x & 0x33333333u) << 2) | ((x & 0xCCCCCCCCu) >> 2);
    x = ((x & 0x55555555u) << 1) | ((x & 0xAAAAAAAAu) >> 1);
    return x;
}

// The second coordinate: Sobol's direction numbers for the primitive polynomial x + 1,
// v_0 = 1/2 and v_k = v_{k-1} xor (v_{k-1} / 2), summed (xor) over the index's set bits.
inline uint32_t sobol_dimension1(uint32_t index) {
    uint32_t x = 0, v = 0x80000000u;
    for (; index; index >>= 1, v ^= v >> 1)
        if (index & 1u) x ^= v;
    return x;
}

// Nested uniform scramble of the leading 24 binary digits of x (those a float in [0, 1) keeps):
// digit k is flipped by one bit of a hash of (seed, k, the digits above k). Two points sharing
// their first k digits get the same flips there, so elementary intervals map onto elementary
// intervals and the net property is kept; each digit, given the ones above, is a fair coin.
inline uint32_t owen_scramble(uint32_t x, uint64_t seed) {
    uint32_t out = 0;
    for (int k = 0; k < 24; ++k) {
        const int bit = 31 - k;
        const uint64_t above = k == 0 ? 0u : uint64_t(x >> (bit + 1));
        const uint64_t h = splitmix64(seed ^ splitmix64((above << 5) | uint64_t(k)));
        const uint32_t digit = ((x >> bit) & 1u) ^ uint32_t(h >> 63);
        out |= digit << bit;
    }
    return out;
}

// Point `index` of the scrambled 2-D sequence, as two uniforms in [0, 1).
inline void scrambled_sobol_2d(uint32_t index, uint64_t seed, float& u0, float& u1) {
    const uint64_t s0 = splitmix64(seed ^ 0x736F626F6C30ull), s1 = splitmix64(seed ^ 0x736F626F6C31ull);
    u0 = static_cast<float>(owen_scramble(sobol_dimension0(index), s0) >> 8) * 0x1p-24f;
    u1 = static_cast<float>(owen_scramble(sobol_dimension1(index), s1) >> 8) * 0x1p-24f;
}

}  // namespace ilp::pathtrace
