// The pieces of solve_requirements() (requirements_solve.cpp): the candidate pool and its
// scalar-lux columns, the requirements as LP limits, and a design from chosen pool lights.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/goal.hpp"
#include "ilp/progress.hpp"
#include "ilp/requirements.hpp"
#include "ilp/sensor.hpp"
#include "requirements/flux_lp.hpp"

namespace ilp {
class RadianceEstimator;
class Scene;
}  // namespace ilp

namespace ilp::requirements {

// A kind of light: a luminaire type of the goal, or (luminaire = -1) an isotropic point.
struct LightKind {
    std::string name;
    int luminaire = -1;
    double flux_max = std::numeric_limits<double>::infinity();
    double flux_min = 0;
    double watts = 0;           // at flux_max
    double cost_per_flux = 1;   // watts / flux_max, or 1 (power = flux) when a kind states no watts
    size_t max_count = 0;
    Vec3 aim{0, 0, 0};
};

struct CandidatePool {
    std::vector<LightKind> kinds;
    std::vector<CandidateSet> sets;   // per kind
    std::vector<uint32_t> kind;       // per candidate
    std::vector<int64_t> candidate;   // per candidate, its index in sets[kind]
    std::vector<Vec3> position;
    size_t sensors = 0;
    std::vector<float> lux;           // candidate j's lx per unit flux at sensor i: [j * sensors + i]
    bool watts_known = false;         // every luminaire states watts: the objective is W
    // The luminaires' profiles (kinds index them), shared by the pools made from this one; null:
    // isotropic lights only.
    std::shared_ptr<const std::vector<EmissionProfile>> profiles;

    size_t size() const { return position.size(); }
    const float* column(size_t j) const { return lux.data() + j * sensors; }
};

// Per region, how much harder than asked the LP is told to work (after a failed check).
struct Tightening {
    double mean = 1;        // times the maintained mean
    double uniformity = 0;  // added to U0
    double max = 1;         // times the max (or the dark level)
};

struct PlacedLight {
    size_t index;   // into the pool
    double flux;
};

CandidatePool build_pool(const Scene& scene, const Goal& goal, const SensorSet& sensors,
                         const CandidateOptions& placement, RadianceEstimator& estimator,
                         const ContributionOptions& contribution, const Progress& progress);
// The pool's columns (again) at `sensors`: the same candidates, in the same order.
void pool_columns(CandidatePool& pool, const SensorSet& sensors, RadianceEstimator& estimator,
                  const ContributionOptions& contribution, const Progress& progress);
std::vector<RegionLimits> region_limits(const Goal& goal, const SensorSet& sensors, const std::vector<Tightening>& tight);
// The LP of the fluxes of `lights` (pool indices) under the region limits, least cost (watts or
// flux), each light within [0, flux_max] of its kind.
FluxProblem subproblem(const CandidatePool& pool, const std::vector<size_t>& lights, const std::vector<RegionLimits>& limits);

// Illuminance (grey, lx) of placed lights at the pool's sensors, and at another sensor set
// through the estimator (the profiles must be set: build_pool sets them).
std::vector<Rgb> pool_illuminance(const CandidatePool& pool, const std::vector<PlacedLight>& lights);
// Scalar lux per unit flux of pool lights `lights` at `sensors` through the estimator:
// [k * sensors.size() + i] (batched calls: a path tracer shares its paths between lights).
std::vector<float> light_columns(const CandidatePool& pool, const std::vector<size_t>& lights, const SensorSet& sensors,
                                 RadianceEstimator& estimator);
std::vector<Rgb> check_illuminance(const CandidatePool& pool, const std::vector<PlacedLight>& lights,
                                   const SensorSet& sensors, RadianceEstimator& estimator);
LightDesign pool_design(const Goal& goal, const CandidatePool& pool, const std::vector<PlacedLight>& lights);
double pool_power(const CandidatePool& pool, const std::vector<PlacedLight>& lights);  // W, or flux

// Steps 2 and 3 of the solve: a least-power set of lights from the pool, or infeasible.
struct SearchResult {
    bool feasible = false;
    bool relaxation_feasible = false;  // false: no design on these candidates meets the requirements
    double relaxation = 0, power = 0;
    std::vector<size_t> lights;
    std::vector<double> flux;
    std::vector<std::string> notes;
    std::vector<size_t> support;  // the candidates the search's first LP lit (a reserve for the GI re-solve)
};
SearchResult search(const CandidatePool& pool, const std::vector<RegionLimits>& limits, const RequirementOptions& options,
                    const std::vector<size_t>& max_count);

// The coverage route (coverage_route.cpp): positions and count from the coverage method's light
// tree over `pool` (the least-squares penalty aiming each lit region at its tightened maintained
// mean, a dark region at 0), each level closed by the flux LP, a cut search at the cheapest
// level's count judged by the LP's power, and the best cut closed by search() over its lights.
// `search_sensors` are the pool's sensors (their regions and weights). Infeasible (with notes)
// when no level meets the limits at its positions.
SearchResult coverage_search(const CandidatePool& pool, const SensorSet& search_sensors,
                             const std::vector<RegionLimits>& limits, const RequirementOptions& options,
                             const std::vector<size_t>& max_count, uint64_t seed);
// The pool restricted to `lights`, in that order (same kinds; columns at the pool's sensors).
CandidatePool subpool(const CandidatePool& pool, const std::vector<size_t>& lights);

// After a failed check: the failing regions' requirements tightened, and the check sensors that
// broke a U0 or max (the worst 32 per region) appended to `search_sensors` as bound rows
// (weight 0). Returns how many were appended.
size_t tighten_after_check(const Goal& goal, const SensorSet& check, const std::vector<Rgb>& at_check,
                           const ComplianceReport& report, double margin, std::vector<Tightening>& tight,
                           SensorSet& search_sensors);

// The interreflection stage of a requirements solve (gi_requirements.cpp): the lights of the
// direct-light design `chosen` traced with the GI estimator at the search sensors, their fluxes
// re-solved by the flux LP (and lights dropped by the same elimination) on those columns, and
// compliance judged with the GI estimator at fresh check sensors (rounds first_round, ...),
// tightened and re-solved where it fails. Where that LP cannot meet the tightened requirements
// (and options.gi_add_candidates), candidates join gi_pool: first `reserve` (pool indices: the
// direct search's other lit candidates), then per failing region the pool candidates brightest
// (direct light) at its darkest search sensors under GI; they are traced and the search re-run.
// Fills out's design-side fields (check, search,
// power, gi_rounds, notes) and returns the lights (indices into `pool`).
std::vector<PlacedLight> gi_resolve(const Goal& goal, const CandidatePool& pool, const std::vector<PlacedLight>& chosen,
                                    const SensorSet& sensors, const SensorSet& search_sensors,
                                    const CheckSampler& check_sampler, size_t first_round, RadianceEstimator& gi,
                                    const RequirementOptions& options, RequirementDesign& out, CandidatePool& gi_pool,
                                    const std::vector<size_t>& reserve = {});

// The lumen-method baseline: per lit region a regular grid on the first kind's candidates, every
// light at full output, N from the lumen method with the utilisation measured at the sensors,
// grown until the check sensors comply (or max_rounds).
std::vector<PlacedLight> lumen_grid(const Goal& goal, const CandidatePool& pool, const SensorSet& sensors,
                                    const SensorSet& check_sensors, RadianceEstimator& estimator, size_t max_rounds,
                                    std::vector<std::string>& notes, size_t& rounds);

}  // namespace ilp::requirements
