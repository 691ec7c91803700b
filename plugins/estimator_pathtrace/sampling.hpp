// Random numbers and hemisphere sampling for the gather paths. The generator is PCG32 with one
// stream per sensor, so sensor i's paths depend on (seed, i) alone: not on the block, the thread
// or the order in which sensors are traced. That gives common random numbers across calls, which
// keeps the Monte Carlo estimate a smooth function of light positions during refinement.
#pragma once
#include <cmath>
#include <cstdint>

#include "embree_scene.hpp"
#include "ilp/splitmix64.hpp"

namespace ilp::pathtrace {

class Pcg32 {
public:
    Pcg32(uint64_t seed, uint64_t stream) : inc_((stream << 1u) | 1u) {
        next();
        state_ += splitmix64(seed);
        next();
    }
    uint32_t next() {
        uint64_t old = state_;
        state_ = old * 6364136223846793005ull + inc_;
        uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }
    // Uniform in [0, 1): 24 random bits, exactly representable as float.
    float uniform() { return static_cast<float>(next() >> 8) * 0x1p-24f; }

private:
    uint64_t state_ = 0;
    uint64_t inc_;
};

// Cosine-weighted direction about the unit normal n (pdf cos/pi), using the branchless
// orthonormal basis of Duff et al. 2017.
inline Float3 sample_cosine_hemisphere(const Float3& n, float u1, float u2) {
    float sign = std::copysign(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float b = n[0] * n[1] * a;
    Float3 t{1.0f + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
    Float3 s{b, sign + n[1] * n[1] * a, -n[1]};
    float r = std::sqrt(u1);
    float phi = 6.28318530717958647692f * u2;
    float x = r * std::cos(phi), y = r * std::sin(phi);
    float z = std::sqrt(std::fmax(0.0f, 1.0f - u1));
    return {x * t[0] + y * s[0] + z * n[0], x * t[1] + y * s[1] + z * n[1],
            x * t[2] + y * s[2] + z * n[2]};
}

}  // namespace ilp::pathtrace
