// The isolux plan of a requirements region (internal to libilp): a top-down picture of the
// region's maintained illuminance in false colour, its isolux lines at labelled levels (a round
// step around the required Em, the Em line drawn bold), the luminaires over it, and the required
// and achieved numbers in the title.
#pragma once
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/goal.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/render.hpp"
#include "ilp/requirements.hpp"
#include "ilp/sensor.hpp"

namespace ilp {
class RadianceEstimator;
class Scene;

namespace render {

struct IsoluxPlan {
    Image image;
    std::vector<double> levels;  // the isolux levels drawn, lx (maintained)
    size_t points = 0;           // raster points evaluated on the region
    bool empty = true;           // the region has no sensors: nothing drawn
};

// The isolux levels for a field up to `top` around the required `em`: multiples of a round step
// (1, 2, 2.5 or 5 times a power of ten, about em / 4), em itself always among them, at most 12.
std::vector<double> isolux_levels(double em, double top);

// Region `region` of a requirements goal: its sensors (of `sensors`) give its footprint across
// the scene's up, its height and normal; the illuminance is evaluated through `estimator` on a
// raster of points there (about `cells` along the longer side) and scaled by the maintenance
// factor. `compliance` (may be null) gives the title's achieved numbers.
IsoluxPlan isolux_plan(const Scene& scene, const Goal& goal, size_t region, const SensorSet& sensors,
                       const std::vector<Light>& lights, RadianceEstimator& estimator,
                       const RegionCompliance* compliance, int cells = 96, int width = 640);

// The file name of region `region`'s plan: isolux_<n>_<name, letters and digits only>.png.
std::string isolux_file_name(const Goal& goal, size_t region);

}  // namespace render
}  // namespace ilp
