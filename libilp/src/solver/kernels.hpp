// Inner products over interleaved RGB vectors ([3i + c] = sensor i, channel c), split by channel.
// Written so that the compiler vectorises them: 24 lanes = a common multiple of 3 and of the
// SIMD width, so every lane always holds the same channel.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace ilp::solver {

// Four floats as one SSE register (GCC and Clang vector extension), for loops written so that
// every build vectorises them the same way. Each lane is one IEEE operation per step, so a lane's
// sums are those of the scalar loop it replaces, bit for bit.
using Float4 = float __attribute__((vector_size(16)));
inline Float4 load4(const float* p) {
    Float4 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store4(float* p, Float4 v) { std::memcpy(p, &v, sizeof v); }

// dot3f's last steps: the 24 lanes summed per channel in lane order, then the tail past the last
// whole block of 24 (8 sensors) in double; a_tail[t] is a's entry e0 + t, e0 = n3 / 24 * 24 (a
// multiple of 3, so t and e0 + t are the same channel).
inline void finish_dot3f(const float acc[24], const float* a_tail, const float* b, size_t n3, double out[3]) {
    double s[3] = {0, 0, 0};
    for (int k = 0; k < 24; ++k) s[k % 3] += acc[k];
    const size_t e0 = n3 / 24 * 24;
    for (size_t e = e0; e < n3; ++e) s[e % 3] += double(a_tail[e - e0]) * double(b[e]);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
}

// Float accumulation (for the full passes over all candidates, where bandwidth rules).
inline void dot3f(const float* a, const float* b, size_t n3, double out[3]) {
    float acc[24] = {};
    for (size_t e = 0; e + 24 <= n3; e += 24)
        for (int k = 0; k < 24; ++k) acc[k] += a[e + k] * b[e + k];
    finish_dot3f(acc, a + n3 / 24 * 24, b, n3, out);
}

// Runs of dot3f's 24-float blocks (8 sensors) where a column is not zero: [begin, end) block
// indices. Every block outside the runs is zero in all 24 entries.
struct BlockRun {
    uint32_t begin, end;
};

// dot3f(a, b) bit for bit, reading only a's runs (and the tail past the last whole block): a
// skipped block adds 0 * b[e] = +-0 to each lane, which leaves a lane unchanged (a lane starts at
// +0 and a float sum is never -0 in round-to-nearest unless both terms are -0), so the lanes see
// the same nonzero terms in the same order. `b` must be finite.
inline void dot3f_runs(const float* a, const float* b, size_t n3, const BlockRun* runs, size_t n_runs,
                       double out[3]) {
    float acc[24] = {};
    for (size_t r = 0; r < n_runs; ++r)
        for (size_t e = 24 * size_t(runs[r].begin), end = 24 * size_t(runs[r].end); e < end; e += 24)
            for (int k = 0; k < 24; ++k) acc[k] += a[e + k] * b[e + k];
    finish_dot3f(acc, a + n3 / 24 * 24, b, n3, out);
}

// dot3f_runs with the runs' blocks stored one after the other in `packed` (a column's nonzero
// blocks copied out in order), followed by the column's tail past its last whole block (n3 % 24
// entries): the same sums, bit for bit, from one sequential stream instead of jumps across the
// column (reading the tail from the column itself cost a cache miss per candidate).
inline void dot3f_packed(const float* packed, const float* b, size_t n3, const BlockRun* runs, size_t n_runs,
                         double out[3]) {
    float acc[24] = {};
    const float* p = packed;
    for (size_t r = 0; r < n_runs; ++r)
        for (size_t e = 24 * size_t(runs[r].begin), end = 24 * size_t(runs[r].end); e < end; e += 24, p += 24)
            for (int k = 0; k < 24; ++k) acc[k] += p[k] * b[e + k];
    finish_dot3f(acc, p, b, n3, out);  // p: the tail, right after the runs' blocks
}

// The runs of a column (appended to `runs`); zero gaps of at most `merge_gap` blocks are read
// through (the same result: they hold zeros) so that a run is worth its loop set-up.
inline void append_block_runs(const float* a, size_t n3, size_t merge_gap, std::vector<BlockRun>& runs) {
    const size_t blocks = n3 / 24;
    size_t b = 0;
    bool open = false;
    size_t begin = 0, last_nonzero = 0;
    for (; b < blocks; ++b) {
        bool zero = true;
        for (int k = 0; k < 24 && zero; ++k) zero = a[24 * b + size_t(k)] == 0;
        if (zero) continue;
        if (open && b - last_nonzero - 1 <= merge_gap) {
            last_nonzero = b;
            continue;
        }
        if (open) runs.push_back({uint32_t(begin), uint32_t(last_nonzero + 1)});
        open = true;
        begin = last_nonzero = b;
    }
    if (open) runs.push_back({uint32_t(begin), uint32_t(last_nonzero + 1)});
}

// dot3d's lanes continued from entry e to the end (whole groups of 6, then the tail), then summed
// per channel: dot3d itself from e = 0, and dot3d_runs past its last whole block.
inline void finish_dot3d(double acc[6], const float* a, const float* b, const float* w, size_t e, size_t n3,
                         double out[3]) {
    for (; e + 6 <= n3; e += 6)
        for (int k = 0; k < 6; ++k) acc[k] += double(a[e + k]) * double(b[e + k]) * double(w[e + k]);
    double s[3] = {acc[0] + acc[3], acc[1] + acc[4], acc[2] + acc[5]};
    for (; e < n3; ++e) s[e % 3] += double(a[e]) * double(b[e]) * double(w[e]);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
}

// Double accumulation of a * b * w (Gram entries and right-hand sides, where accuracy rules).
inline void dot3d(const float* a, const float* b, const float* w, size_t n3, double out[3]) {
    double acc[6] = {};
    finish_dot3d(acc, a, b, w, 0, n3, out);
}

// dot3d(a, b, w) bit for bit, reading only a's runs (dot3f_runs's blocks; 24 is a multiple of
// dot3d's 6 lanes, so every lane keeps its channel), then dot3d's own tail past the last whole
// block: a skipped entry adds (+-0) * b * w = +-0 to a lane, which leaves it unchanged (a lane
// starts at +0 and a sum is -0 only if both terms are). `b` and `w` must be finite.
inline void dot3d_runs(const float* a, const float* b, const float* w, size_t n3, const BlockRun* runs,
                       size_t n_runs, double out[3]) {
    double acc[6] = {};
    for (size_t r = 0; r < n_runs; ++r)
        for (size_t e = 24 * size_t(runs[r].begin), end = 24 * size_t(runs[r].end); e < end; e += 6)
            for (int k = 0; k < 6; ++k) acc[k] += double(a[e + k]) * double(b[e + k]) * double(w[e + k]);
    finish_dot3d(acc, a, b, w, n3 / 24 * 24, n3, out);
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

// The sensors where a column is not zero in every channel (its visibility pattern), split the
// way dot3d's six lanes see them: even sensors feed lanes 0-2, odd ones lanes 3-5, and the last
// sensor of an odd count is dot3d's tail.
struct NonzeroSensors {
    std::vector<uint32_t> even, odd, tail;

    void assign(const float* a, size_t n3) {
        even.clear();
        odd.clear();
        tail.clear();
        const size_t main = n3 / 6 * 6;
        for (size_t e = 0; e < n3; e += 3) {
            if (a[e] == 0 && a[e + 1] == 0 && a[e + 2] == 0) continue;
            const uint32_t i = uint32_t(e / 3);
            (e >= main ? tail : (i & 1) ? odd : even).push_back(i);
        }
    }
    // f(i) for every nonzero sensor i (in no particular order).
    template <class F>
    void for_each(F f) const {
        for (const std::vector<uint32_t>* part : {&even, &odd, &tail})
            for (uint32_t i : *part) f(i);
    }
};

// weighted_copy(a, w) at a's nonzero sensors `nz` only (the entries dot3s reads); the others
// are left as they were.
inline void weighted_copy_at(const float* a, const float* w, const NonzeroSensors& nz, double* aw) {
    nz.for_each([&](uint32_t i) {
        for (size_t e = 3 * size_t(i); e < 3 * size_t(i) + 3; ++e) aw[e] = double(a[e]) * double(w[e]);
    });
}

// dot3w(aw, b) bit for bit, from a's nonzero sensors only: a skipped term is an exact zero, and
// the others are summed in dot3d's lanes in dot3d's order. Most columns are zero over most
// sensors (shadows, back faces), so a light's Gram row costs a fraction of the dense pass.
inline void dot3s(const double* aw, const NonzeroSensors& nz, const float* b, double out[3]) {
    double a0 = 0, a1 = 0, a2 = 0, a3 = 0, a4 = 0, a5 = 0;
    for (uint32_t i : nz.even) {
        const size_t e = 3 * size_t(i);
        a0 += aw[e] * double(b[e]);
        a1 += aw[e + 1] * double(b[e + 1]);
        a2 += aw[e + 2] * double(b[e + 2]);
    }
    for (uint32_t i : nz.odd) {
        const size_t e = 3 * size_t(i);
        a3 += aw[e] * double(b[e]);
        a4 += aw[e + 1] * double(b[e + 1]);
        a5 += aw[e + 2] * double(b[e + 2]);
    }
    double s[3] = {a0 + a3, a1 + a4, a2 + a5};
    for (uint32_t i : nz.tail)
        for (size_t c = 0; c < 3; ++c) s[c] += aw[3 * size_t(i) + c] * double(b[3 * size_t(i) + c]);
    out[0] = s[0];
    out[1] = s[1];
    out[2] = s[2];
}

}  // namespace ilp::solver
