// Requirements goals (goal.hpp, GoalKind::Requirements): a design that meets a lighting
// standard's numbers in every region with the least installed power, and the compliance check
// that says whether a design does. Illuminance is the scalar lux of the report: the mean of a
// sensor's three channels (report.hpp). See docs/requirements.md.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/goal.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class RadianceEstimator;
class Scene;

// One region of a requirements goal: what it asks, and what a design gives at a sensor set.
struct RegionCompliance {
    std::string name;
    Requirement required;
    size_t sensors = 0;
    double mean = 0, min = 0, max = 0;  // new-installation illuminance, lx
    double maintained = 0;              // maintenance_factor * mean: what is compared with Em
    double uniformity = 0;              // U0 = min / mean (0 when mean = 0)
    bool compliant = false;
    std::string failure;                // empty when compliant, else which requirement fails by how much
};

struct ComplianceReport {
    double maintenance_factor = 0.8, dark_level = 5;
    size_t sensors = 0;
    std::vector<RegionCompliance> regions;  // in Goal::regions order
    bool compliant = false;                 // every region
};

// The requirements of `goal` checked at `sensors` with `illuminance` there (result[i] at
// sensors[i], any unit the goal's numbers are in: lx). A region without sensors is reported
// non-compliant. Throws ilp::Error for a goal that is not a requirements goal or a size mismatch.
ILP_API ComplianceReport check_compliance(const Goal& goal, const SensorSet& sensors, const std::vector<Rgb>& illuminance);

struct RequirementOptions {
    std::string method = "lp";       // "lp": the LP-driven search; "lumen-grid": the baseline
    // Where the LP search's positions and count come from: "elimination" (the LP over every
    // candidate, then lights dropped), "coverage" (the coverage method's light tree and a cut
    // search judged by the LP's power, closed by the LP), or "best" (both, each with its own
    // compliance rounds; the compliant design with the least power is kept).
    std::string positions = "best";
    size_t coverage_iterations = 200;  // the coverage cut search's annealing iterations (LPs)
    size_t coverage_patience = 60;     // ... it stops after this many without a cheaper cut
    size_t coverage_mutations = 12;    // ... a mutation picks among this many complements
    // ... and it stops once its LPs (the tree levels' included) have held this many lights x
    // sensors in all: an LP over 240 lights x 1,200 rows takes CLP about 0.2 s, so a large pool's
    // cut search is bounded by this (deterministic), a small one's by the iterations.
    double coverage_lp_budget = 1.5e7;
    // The count reduction drops a light while the power stays within this fraction of the
    // relaxation's (the LP over every admissible candidate, a lower bound on any design's power).
    double count_tolerance = 0.02;
    size_t compliance_rounds = 6;    // at most this many re-solves with tightened requirements
    double tighten_margin = 0.02;    // each re-solve asks this much more than the shortfall seen
    // The LP search refuses (ilp::Error naming the sizes) a pool whose candidates x sensors pass
    // this: a dense LP that large takes CLP minutes (the demo: 3,270 x 600 = 2e6, about 1 s).
    double max_lp_entries = 5e6;
    // Interreflection (null: none). With the LP search: after the direct-light design, its lights
    // are traced with this estimator, their fluxes re-solved by the LP (lights dropped by the same
    // elimination) on those columns, and compliance is judged with it at fresh check sensors
    // (tightened and re-solved where it fails, at most compliance_rounds more times). With the
    // lumen grid: its utilisation and checks use it. The caller owns it.
    RadianceEstimator* gi_estimator = nullptr;
    // With interreflection, where the LP at the design's positions cannot meet a requirement the
    // GI check failed: candidates are added (the direct search's reserve, then the candidates
    // brightest where the failing region is darkest), traced with the GI estimator, and the LP
    // search re-run over them. false: the positions stay the direct design's.
    bool gi_add_candidates = true;
};

// One route of the LP search (RequirementOptions::positions), as its compliance rounds left it.
struct RequirementRoute {
    std::string name;          // "elimination" or "coverage"
    bool found = false;        // false: the route found no design (see the notes)
    bool compliant = false;    // at its last round's independent check sensors (direct light)
    size_t lights = 0, rounds = 0;
    double power = 0;          // W with luminaires, else total flux
};

struct RequirementDesign {
    LightDesign design;              // lights (flux, luminaire, dimming, watts), schedule, installed W
    ComplianceReport search;         // at the sensors the LP was solved on
    ComplianceReport check;          // at the independent check sensors
    double relaxation_power = 0;     // the LP over all candidates: W with luminaires, else flux
    double power = 0;                // the design's: installed W with luminaires, else sum of flux
    size_t rounds = 0;               // solves (1 + the tightening rounds used)
    std::vector<std::string> notes;  // what the search did, for the summary
    // The LP search's routes tried (RequirementOptions::positions) and the one kept.
    std::vector<RequirementRoute> routes;
    std::string positions;           // the route of the design: "elimination" or "coverage"
    size_t gi_added = 0;             // candidates the GI re-solve added to the direct design's
    // With options.gi_estimator: `check`, `search` and `power` are the interreflected design's;
    // the direct-light design it started from is summarised here.
    bool gi = false;
    size_t gi_rounds = 0;            // GI re-solves (LP search)
    ComplianceReport direct_check;   // the direct-light design at its (direct) check sensors
    double direct_power = 0;
    size_t direct_lights = 0;
};

// The check sensors of a round (0, 1, ...): an independent, denser set each time (another seed,
// more sensors), drawn as the goal's are.
using CheckSampler = std::function<SensorSet(size_t round)>;

// The goal a round's check sensors are drawn from: the same goal with another seed (one per
// round) and four times the sensors, per region where a region states its own count (capped at
// Goal::kMaxSensors). What `ilp solve`'s CheckSampler and bench_table's draw from.
ILP_API Goal compliance_check_goal(const Goal& goal, size_t round);

// Lights that meet every requirement of `goal` at `sensors` with the least power, checked at
// the sampler's sensors and re-solved where the check fails (at most options.compliance_rounds
// times: a short mean is raised by its shortfall, and the check sensors that broke a U0 or max
// join the search; a design still failing is returned with check.compliant = false). The
// positions and count come from the LP elimination, the coverage route, or both
// (options.positions; the compliant design with the least power is kept). With
// luminaires, candidates are each type's admissible positions (its mount) and power is
// sum watts * dimming; without, isotropic lights of unbounded flux and power = sum flux. Throws
// ilp::Error when the goal cannot be met even with every candidate at full output, naming the
// region and by how much.
ILP_API RequirementDesign solve_requirements(const Scene& scene, const Goal& goal, const SensorSet& sensors,
                                     const CheckSampler& check, const CandidateOptions& placement,
                                     RadianceEstimator& estimator, const RequirementOptions& options = {},
                                     const ContributionOptions& contribution = {}, const Progress& progress = {});

}  // namespace ilp
