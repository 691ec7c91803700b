// The illuminance report a lighting designer reads: per goal region the target and what the
// design achieves at the sensors (mean, min, max, uniformity), per light its position and flux;
// and the solver's history as plots (paper Fig. 5 and Fig. 8) in SVG.
//
// One number per sensor: the mean of its three channels. For a grey goal (all channels equal,
// the usual case in lux) that is exactly the illuminance; for a coloured one it is the average
// over channels, in the goal's unit. The relative error keeps all three channels (like the
// solver's): ‖E_res − E_goal‖₂ / ‖E_goal‖₂ over the region's sensors, in %.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/goal.hpp"
#include "ilp/math.hpp"
#include "ilp/requirements.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class RadianceEstimator;

struct RegionReport {
    std::string name;
    size_t sensors = 0;
    double target = 0;          // mean target over the region's sensors
    double mean = 0, min = 0, max = 0;  // achieved, over the region's sensors
    double uniformity = 0;      // U0 = Emin / Emean (0 when Emean = 0)
    double min_max_ratio = 0;   // Ud = Emin / Emax
    double error_percent = 0;   // relative L2 error over the region's sensors and channels
    double mean_deviation_percent = 0;  // (mean − target) / target, 0 when target = 0
    double bound_percent = -1;        // the best any design on the candidate grid can do here
                                      // (LightDesign::regions), -1 when unknown or dark
    double unreachable_percent = 0;   // share of the region's area no light can reach
};

struct IlluminanceReport {
    std::string goal_unit, flux_unit, estimator;
    // What light the numbers count: "with interreflection" (an estimator with global
    // illumination), "direct light only (no interreflection)", or empty (unknown).
    std::string illumination;
    size_t sensor_count = 0;
    double error_percent = 0;   // all sensors, all channels (what the design's error quotes)
    double bound_percent = -1;  // LightDesign::bound_error (-1: not computed)
    double total_flux = 0;      // sum over lights of the channel-mean flux
    std::vector<RegionReport> regions;  // in Goal::regions order; regions without sensors omitted
    std::vector<Light> lights;
    // Luminaire designs: the schedule (type, count, total W), installed watts and W/m^2.
    std::vector<ScheduleRow> schedule;
    double installed_watts = 0, watts_per_m2 = 0;
    // Requirements goals: each region's requirement checked at these sensors (requirements.hpp).
    bool has_compliance = false;
    ComplianceReport compliance;
    // Requirements goals with plan views: per region (Goal::regions order) the file name of its
    // isolux plan in the output folder (empty: none).
    std::vector<std::string> isolux_plans;
};

// Irradiance of the design's lights at the sensors, in the goal's unit (replaces the
// estimator's sensors; the estimator must already know the scene). Lights that name a
// luminaire emit through its profile in `luminaires` (the goal's).
ILP_API std::vector<Rgb> sensor_irradiance(const SensorSet& sensors, const std::vector<Light>& lights,
                                   RadianceEstimator& estimator, const std::vector<Luminaire>& luminaires = {});

ILP_API IlluminanceReport make_illuminance_report(const Goal& goal, const SensorSet& sensors,
                                          const LightDesign& design, RadianceEstimator& estimator);
// From already computed irradiance (result[i] at sensors[i]). Throws ilp::Error on a size mismatch.
ILP_API IlluminanceReport make_illuminance_report(const Goal& goal, const SensorSet& sensors,
                                          const LightDesign& design, const std::vector<Rgb>& result);

ILP_API std::string report_to_text(const IlluminanceReport& report);  // aligned tables for a terminal
ILP_API std::string report_to_json(const IlluminanceReport& report);  // an object; see README "What a solve writes"

// Error (%) against the number of lights over the tree cuts: tree error and annealed error
// (paper Fig. 8), with the final design marked. A design without cut history gives a plot that
// says so.
ILP_API std::string plot_cuts_svg(const LightDesign& design);
// Annealing convergence (paper Fig. 5): best error (%) against iteration, one line per annealed cut.
ILP_API std::string plot_annealing_svg(const LightDesign& design);

}  // namespace ilp
