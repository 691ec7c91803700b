// The estimator-independent coverage solver (paper §3.3-3.6):
//   NNLS over all candidates -> light tree by coverage -> top-down cut search with simulated
//   annealing -> Nelder-Mead refinement of the continuous positions with nested NNLS.
#pragma once
#include "ilp/export.hpp"
#include <cstdint>
#include <string>

#include "ilp/candidates.hpp"
#include "ilp/column_source.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

struct SolveOptions {
    std::string method = "coverage";   // coverage | hld | nnls-threshold | greedy | greedy+refine
    double eps_opt = 0.25;             // cuts with a tree error above this are not annealed
    double eps_improv = 0.1;           // stop when the relative improvement falls below this
    size_t improv_patience = 2;        // ... for this many consecutive cuts (the paper: 1); one
                                       // unlucky annealing run then does not end the traversal
    size_t max_lights = 0;             // 0 = no limit
    size_t exact_lights = 0;           // 0 = let eps_improv decide
    double presence_threshold = 1e-3;  // P_initial keeps a_j > threshold * max a
    size_t annealing_iterations = 1000;
    size_t annealing_patience = 200;   // a cut's annealing stops after this many iterations
                                       // without a new best (it has converged; saves time)
    size_t mutation_candidates = 12;   // m: pick among the m most similar complements
    bool refine = true;                // Nelder-Mead on continuous positions (§3.6)
    size_t refine_sweeps = 10;         // light-by-light simplex sweeps (each restarts at half the step;
                                       // they stop early once a sweep gains < 0.1 %)
    bool refine_search = true;         // after refinement, prune / grow / relocate lights judged on the
                                       // refined error (the count was chosen on grid errors, which
                                       // quantisation dominates); needs refine
    double min_light_gain = 0.1;       // ... a light must improve the refined error by this many
                                       // percentage points to be added or kept
    double bound_ratio = 1.25;         // ... and while the error is above this times the bound
                                       // (LightDesign::bound_error; and above the bound + 1 point), a
                                       // light that improves it by bound_eps_improv is added
                                       // (instead of eps_improv); 0 = off
    double bound_eps_improv = 0.02;
    double hld_weak_threshold = 0.05; // hld: prune a sampled light delivering less than this fraction
                                      // of what the level's lights deliver together (Lin et al.: 1-5 %)
    uint64_t seed = 1;
    unsigned threads = 0;              // 0 = hardware concurrency; results do not depend on it
};

// `contributions` are the candidates' columns at `sensors` (compute_contributions), and `source`
// gives the columns of positions off the grid (refinement, HLD) at the same sensors: it is all the
// solver sees of light transport. Throws ilp::Error on contradictory options, an empty goal,
// all-zero targets, a goal no candidate reaches (naming the regions), or a source made for other
// sensors.
ILP_API LightDesign solve(const SensorSet& sensors, const CandidateSet& candidates,
                  const ContributionMatrix& contributions, const ColumnSource& source,
                  const SolveOptions& options = {}, const Progress& progress = {});

// Relative L2 error (%) of a set of lights at the sensors, evaluated through the source (made
// for these sensors): the number every method reports, recomputed independently of how the
// lights were found.
ILP_API double design_error(const SensorSet& sensors, const std::vector<struct Light>& lights,
                    const ColumnSource& source);

// Luminaire designs (a goal with "luminaires"): candidates are, per luminaire type, its
// admissible positions (on its mount when it has one, else as `placement` says), evaluated
// through the type's profile and aim (the estimator needs emission profiles); the solver picks
// each light's type among them (respecting max_count), refines positions along the mounts and
// fits the fluxes within 0 <= flux <= flux_max (a light below its flux_min is held at it or
// switched off, whichever leaves the smaller error).
// Fluxes are in the goal's flux unit (flux_max too). Fills the lights' luminaire, aim, dimming
// and watts, the schedule and installed_watts (watts_per_m2 needs the goal's area: the caller
// finishes the design with fill_watts_per_m2(), goal.hpp). A type aimed "free" is tried at down
// and at two rings of tilts (max_tilt / 2 and max_tilt) by the discrete stages, and each such
// light's aim is then refined continuously within max_tilt of down beside its position; every
// light of it leaves with a unit aim within max_tilt of -up. Throws ilp::Error as solve() does.
ILP_API LightDesign solve_luminaires(const class Scene& scene, const SensorSet& sensors, const std::vector<Luminaire>& luminaires,
                             const CandidateOptions& placement, const ColumnSource& source,
                             const SolveOptions& options = {}, const ContributionOptions& contribution = {},
                             const Progress& progress = {});

// design_error for a design that may hold luminaires (evaluated through their profiles).
ILP_API double design_error(const SensorSet& sensors, const std::vector<struct Light>& lights,
                    const std::vector<Luminaire>& luminaires, const ColumnSource& source);

}  // namespace ilp
