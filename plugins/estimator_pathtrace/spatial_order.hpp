// Points sorted along a Morton curve over their bounding box: the order in which lights share
// ray packets (nearby lights, similar shadow-ray directions) and in which sensors are grouped
// into path-sharing tiles (path_sharing.hpp). The curve is the plugins' common one
// (plugins/common/morton_order.hpp); a block of at most eight points keeps the host's order.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "morton_order.hpp"  // plugins/common (ilp_plugin_embree's include folder)

namespace ilp::pathtrace {

// `points`: 3 floats per point. For lights, measured 1.2-1.3x faster than the host's order.
inline std::vector<uint32_t> spatial_order(const float* points, size_t count) {
    if (count > 8) return ilp::common::morton_order(points, count, 3);
    std::vector<uint32_t> order(count);
    for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(i);
    return order;
}

}  // namespace ilp::pathtrace
