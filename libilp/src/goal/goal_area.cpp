// goal_area(): the surface a goal asks light for, to quote a design's power density over (and
// fill_watts_per_m2(), that density for a design).
#include <cmath>
#include <vector>

#include "ilp/goal.hpp"
#include "ilp/scene.hpp"

namespace ilp {

double goal_area(const Scene& scene, const Goal& goal) {
    std::vector<char> counted(scene.triangle_count(), 0);
    double area = 0;
    for (const GoalRegion& r : goal.regions)
        for (uint32_t t : r.select.select(scene, r.name)) {
            if (counted[t]) continue;
            counted[t] = 1;
            area += double(scene.triangle_area(t));
        }
    return area;
}

double fill_watts_per_m2(LightDesign& design, const Scene& scene, const Goal& goal) {
    const double area = goal_area(scene, goal);
    design.watts_per_m2 = area > 0 && std::isfinite(area) ? design.installed_watts / area : 0.0;
    return design.watts_per_m2;
}

}  // namespace ilp
