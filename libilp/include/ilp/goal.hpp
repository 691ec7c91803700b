// The goal: what illumination the designer wants, and where. Three kinds:
//  - regions:      surfaces selected by name/box/facing, each with an RGB target and weight;
//  - painted:      the target is the mesh's per-vertex colour (times `paint_scale`);
//  - ground_truth: known lights whose irradiance (through the chosen estimator) is the target;
//  - requirements: a lighting standard's numbers per region (maintained illuminance, uniformity,
//                  a maximum, or "keep dark"), met with the least installed power
//                  (docs/requirements.md).
// See README "Goal files" for the JSON format.
#pragma once
#include "ilp/export.hpp"
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ilp/luminaire.hpp"
#include "ilp/math.hpp"
#include "ilp/selector.hpp"

namespace ilp {

enum class GoalKind { Regions, Painted, GroundTruth, Requirements };

// What a requirements goal asks of one region, in lx (EN 12464-1's quantities). The maintained
// illuminance is the region's MEAN after maintenance: maintenance_factor * mean(E) >= maintained,
// with E the new installation's illuminance. Uniformity U0 = min(E) / mean(E) >= uniformity.
// `max` bounds every sensor's new-installation illuminance; a dark region keeps every sensor at
// or below Goal::dark_level.
struct Requirement {
    double maintained = 0;          // Em, lx (0 for a dark region)
    double uniformity = 0;          // U0 minimum, 0 .. 1 (0: none)
    std::optional<double> max;      // lx, at every sensor (new installation)
    bool dark = false;
    std::string activity;           // the preset named, if any (its values fill what the user left out)
};

struct GoalRegion {
    std::string name;
    Selector select;
    Rgb target;            // 0 is legal: "keep this dark"
    float weight = 1.0f;
    int sensors = -1;      // explicit sensor count, or -1: share of Goal::sensor_count by area
    std::optional<Requirement> requirement;  // requirements goals only (target = maintained / MF)
};

struct GroundTruthLight {
    GroundTruthLight() = default;
    GroundTruthLight(Vec3 position_, Rgb flux_) : position(position_), flux(flux_) {}

    Vec3 position;
    Rgb flux;              // in the goal's unit (e.g. lm for a goal in lx)
    int luminaire = -1;    // index into Goal::luminaires, or -1: an isotropic point
    std::optional<Vec3> aim;  // unit; overrides the luminaire's own aim (only with a luminaire)
};

// Where lights may go, as a goal file states it ("placement"); a command line overrides each
// value it is given (CandidateOptions are built from both, see apply_placement()).
struct Placement {
    std::optional<Selector> mount;          // lights on these surfaces ...
    std::optional<float> mount_offset;      // ... this far off them
    std::optional<Bounds> box;              // lights inside this box
    std::optional<float> min_distance_geometry, min_distance_goal, near_geometry;
    std::optional<bool> outside;            // lights may go into the air outside the building
    std::optional<bool> keep_unreachable;   // keep sensors that no light can reach
};

struct ILP_API Goal {
    // The most sensors a goal may ask for (in all, and per region): 10 M sensors already make a
    // 400 MB sensor set and a contribution matrix no budget holds.
    static constexpr int kMaxSensors = 10000000;

    GoalKind kind = GoalKind::Regions;
    std::string unit = "W/m^2";      // unit of every target; lights come out in the matching flux unit
    std::vector<GoalRegion> regions; // for painted / ground-truth goals: where sensors go (targets unused)
    std::vector<GroundTruthLight> lights;  // ground_truth only
    int sensor_count = 500;
    uint64_t seed = 1;
    float offset = 1e-3f;            // sensors sit this far off the surface, in scene units
    float paint_scale = 1.0f;        // painted only: target = vertex colour * paint_scale
    std::optional<Rgb> unpainted;    // painted only: a triangle touching this colour is no goal
    Placement placement;             // where lights may go (optional in the file)
    // Light fixtures the design is made of ("luminaires"); empty: isotropic points of unbounded
    // flux, the paper's lights. Photometric files are loaded when the goal is parsed.
    std::vector<Luminaire> luminaires;
    // Requirements goals: the maintenance factor MF (the design's new-installation mean times MF
    // must reach each region's maintained illuminance) and the level a dark region stays under.
    double maintenance_factor = 0.8;
    double dark_level = 5.0;  // lx
    std::string source = "<memory>";

    // Parses a goal JSON file. Throws ilp::Error with file, line and field on any problem.
    static Goal load(const std::string& path);
    static Goal parse(const std::string& json_text, const std::string& source_name = "<memory>");
};

// Distributes sensors uniformly by area over the selected surfaces (stratified, seeded,
// deterministic). Targets of ground-truth goals are left at 0 (see ground_truth.hpp).
// Throws ilp::Error for unknown names (listing those that exist) or a region selecting nothing.
ILP_API std::vector<struct Sensor> sample_sensors(const class Scene& scene, const Goal& goal);

// What sampling found, per region (same order as Goal::regions).
struct RegionSampling {
    size_t drawn = 0;        // points drawn
    size_t unreachable = 0;  // of them, refused by the filter (no light can arrive there)
    size_t sensors = 0;      // sensors kept
    // Share of the region's area that the filter refuses (a Monte Carlo estimate).
    double unreachable_fraction() const { return drawn ? double(unreachable) / double(drawn) : 0.0; }
};
struct SensorSamplingReport {
    std::vector<RegionSampling> regions;
};

// As above, but a point the filter refuses (e.g. AdmissibleSpace::faces_admissible: no light
// can arrive there) is dropped and another one drawn in its place, so each region keeps its
// count wherever it has reachable area. The first draw of each region is the unfiltered one, so
// a filter that refuses nothing gives exactly the sensors above.
using SensorFilter = std::function<bool(const struct Sensor&)>;
ILP_API std::vector<struct Sensor> sample_sensors(const class Scene& scene, const Goal& goal, const SensorFilter& keep,
                                          SensorSamplingReport* report = nullptr);

// The area of the goal's surfaces (every triangle some region selects, counted once), in scene
// units squared: what a design's installed W/m^2 is quoted over.
ILP_API double goal_area(const class Scene& scene, const Goal& goal);
// A luminaire design's power density: sets design.watts_per_m2 to its installed_watts over
// goal_area() (0 when the goal's surfaces have no area) and returns it. solve_luminaires()
// knows no goal, so its callers finish the design with this.
ILP_API double fill_watts_per_m2(LightDesign& design, const class Scene& scene, const Goal& goal);

ILP_API std::string flux_unit_for(const std::string& goal_unit);  // "lx" -> "lm", "W/m^2" -> "W"

// The activity presets of a requirements goal ("activity": name), EN 12464-1 values
// (docs/requirements.md cites the table entries). Empty optional for an unknown name.
ILP_API std::optional<Requirement> activity_preset(const std::string& name);
ILP_API std::vector<std::string> activity_names();

}  // namespace ilp
