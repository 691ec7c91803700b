// Points sorted along a Morton (Z-order) curve over their bounding box, header-only and free of
// any ray-tracing library, so that every in-tree plugin can order its work spatially: rays from
// neighbouring sensors toward one light visit the same BVH nodes, and run one after the other.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ilp::common {

// Indices 0..count-1 of the points at xyz[stride * i] (three floats each) in Morton order of a
// 21-bit-per-axis grid over their bounds. Ties keep the given order, so the permutation is a
// function of the points alone.
inline std::vector<uint32_t> morton_order(const float* xyz, size_t count, size_t stride) {
    std::vector<uint32_t> order(count);
    for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(i);
    if (count <= 2) return order;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], xyz[stride * i + c]);
            hi[c] = std::max(hi[c], xyz[stride * i + c]);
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
            const float extent = hi[c] - lo[c];
            const float t = extent > 0 ? std::clamp((xyz[stride * i + c] - lo[c]) / extent, 0.0f, 1.0f) : 0.0f;
            m |= spread(static_cast<uint64_t>(t * 2097151.0f)) << c;
        }
        code[i] = m;
    }
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });
    return order;
}

}  // namespace ilp::common
