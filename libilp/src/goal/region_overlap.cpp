#include "goal/region_overlap.hpp"

#include "goal/region_label.hpp"

#include <map>
#include <string>
#include <utility>

#include "scene/mesh_data.hpp"

namespace ilp::goal {

namespace {


std::string rgb_text(const Rgb& c) {
    if (c.r == c.g && c.g == c.b) return std::to_string(c.r);
    return "[" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + "]";
}

}  // namespace

void warn_conflicting_regions(const Goal& goal, const std::vector<std::vector<uint32_t>>& selections,
                              size_t triangle_count) {
    if (goal.kind != GoalKind::Regions && goal.kind != GoalKind::Requirements) return;
    std::vector<int32_t> owner(triangle_count, -1);  // the first region selecting each triangle
    std::map<std::pair<size_t, size_t>, size_t> shared;  // (earlier, later) -> triangles in common
    for (size_t r = 0; r < selections.size() && r < goal.regions.size(); ++r)
        for (uint32_t t : selections[r]) {
            if (t >= triangle_count) continue;
            if (owner[t] < 0) {
                owner[t] = int32_t(r);
                continue;
            }
            const size_t first = size_t(owner[t]);
            if (!(goal.regions[first].target == goal.regions[r].target)) ++shared[{first, r}];
        }
    size_t shown = 0;
    for (const auto& [pair, count] : shared) {
        if (shown++ == 8) {
            ilp::scene::warn(goal.source + ": " + std::to_string(shared.size() - 8) + " more pairs of regions share triangles with different targets");
            break;
        }
        ilp::scene::warn(goal.source + ": " + region_label(goal, pair.second) + " and " + region_label(goal, pair.first) + " share " +
                     std::to_string(count) + " triangle(s) but ask for different targets (" +
                     rgb_text(goal.regions[pair.second].target) + " vs " + rgb_text(goal.regions[pair.first].target) +
                     "): the design can meet neither there; narrow one region (box, facing, group)");
    }
}

}  // namespace ilp::goal
