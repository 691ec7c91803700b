// A measurement point s_i of the paper: where irradiance is measured and what is wanted there.
#pragma once
#include <cstdint>
#include <vector>

#include "ilp/math.hpp"

namespace ilp {

struct Sensor {
    Vec3 position;          // already offset a little along `normal`
    Vec3 normal;            // unit, pointing to the side that is measured
    Rgb target;             // I_goal(s_i), in the goal's unit
    float weight = 1.0f;    // relative importance in the least-squares objective
    uint32_t region = 0;    // index into Goal::regions() (0 for painted / ground-truth goals)
    uint32_t triangle = 0;  // triangle it lies on
};

using SensorSet = std::vector<Sensor>;

}  // namespace ilp
