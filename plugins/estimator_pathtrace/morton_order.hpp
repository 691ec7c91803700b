// Points sorted along a Morton curve over their bounding box: the order in which lights share
// ray packets (nearby lights, similar shadow-ray directions) and in which sensors are grouped
// into path-sharing tiles (path_sharing.hpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ilp::pathtrace {

// `lights`: 3 floats per point. For lights, measured 1.2-1.3x faster than the host's order.
inline std::vector<uint32_t> spatial_order(const float* lights, size_t count) {
    std::vector<uint32_t> order(count);
    for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(i);
    if (count <= 8) return order;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], lights[3 * i + c]);
            hi[c] = std::max(hi[c], lights[3 * i + c]);
        }
    auto spread = [](uint64_t x) {  // 21 bits -> every third bit of 63
        x &= 0x1FFFFF;
        x = (x | x << 32) & 0x1F00000000FFFFull;
        x = (x | x << 16) & 0x1F0000FF0000FFull;
        x = (x | x << 8) & 0x100F00F00F00F00Full;
        x = (x | x << 4) & 0x10C30C30C30C30C3ull;
        x = (x | x << 2) & 0x1249249249249249ull;
        return x;
    };
    std::vector<uint64_t> code(count);
    for (size_t i = 0; i < count; ++i) {
        uint64_t m = 0;
        for (int c = 0; c < 3; ++c) {
            float extent = hi[c] - lo[c];
            float t = extent > 0 ? (lights[3 * i + c] - lo[c]) / extent : 0.0f;
            m |= spread(static_cast<uint64_t>(t * 2097151.0f)) << c;
        }
        code[i] = m;
    }
    // Ties keep the host's order, so the permutation is a function of the block alone.
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });
    return order;
}

}  // namespace ilp::pathtrace
