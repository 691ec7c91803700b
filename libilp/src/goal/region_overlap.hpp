// Two regions of a regions goal that select the same triangles but ask for different targets
// contradict each other there (300 lx and 0 lx on one floor): the solver can only split the
// difference. Not an error (overlaps with one target are a normal way to add weight), but the
// user is told, with both regions and how many triangles they share.
#pragma once
#include <cstdint>
#include <vector>

#include "ilp/goal.hpp"

namespace ilp::goal {

void warn_conflicting_regions(const Goal& goal, const std::vector<std::vector<uint32_t>>& selections,
                              size_t triangle_count);

}  // namespace ilp::goal
