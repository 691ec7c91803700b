// Inner products over interleaved RGB vectors ([3i + c] = sensor i, channel c), split by channel.
// Written so that the compiler vectorises them: 24 lanes = a common multiple of 3 and of the
// SIMD width, so every lane always holds the same channel.
#pragma once
#include <cstddef>

namespace ilp::solver {

// Float accumulation (for the full passes over all candidates, where bandwidth rules).
inline void dot3f(const float* a, const float* b, size_t n3, double out[3]) {
    float acc[24] = {};
    size_t e = 0;
    for (; e + 24 <= n3; e += 24)
        for (int k = 0; k < 24; ++k) acc[k] += a[e + k] * b[e + k];
    double s[3] = {0, 0, 0};
    for (int k = 0; k < 24; ++k) s[k % 3] += acc[k];
    for (; e < n3; ++e) s[e % 3] += double(a[e]) * double(b[e]);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
}

// Double accumulation of a * b * w (Gram entries and right-hand sides, where accuracy rules).
inline void dot3d(const float* a, const float* b, const float* w, size_t n3, double out[3]) {
    double acc[6] = {};
    size_t e = 0;
    for (; e + 6 <= n3; e += 6)
        for (int k = 0; k < 6; ++k) acc[k] += double(a[e + k]) * double(b[e + k]) * double(w[e + k]);
    double s[3] = {acc[0] + acc[3], acc[1] + acc[4], acc[2] + acc[5]};
    for (; e < n3; ++e) s[e % 3] += double(a[e]) * double(b[e]) * double(w[e]);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
}

// a .* w in double (exact: a float times a float fits a double's mantissa), for dot3w.
inline void weighted_copy(const float* a, const float* w, size_t n3, double* aw) {
    for (size_t e = 0; e < n3; ++e) aw[e] = double(a[e]) * double(w[e]);
}

// dot3d(a, b, w) from aw = weighted_copy(a, w), bit for bit: (a w) b and (a b) w both round the
// same exact product once, and the sums run in the same order. One multiply and one conversion
// fewer per entry, for the many inner products of one column with the columns of a design.
inline void dot3w(const double* aw, const float* b, size_t n3, double out[3]) {
    double acc[6] = {};
    size_t e = 0;
    for (; e + 6 <= n3; e += 6)
        for (int k = 0; k < 6; ++k) acc[k] += aw[e + k] * double(b[e + k]);
    double s[3] = {acc[0] + acc[3], acc[1] + acc[4], acc[2] + acc[5]};
    for (; e < n3; ++e) s[e % 3] += aw[e] * double(b[e]);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
}

}  // namespace ilp::solver
