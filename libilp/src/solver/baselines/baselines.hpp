// The methods the coverage solver is compared against (paper §2 and §4, Table 1). They share
// everything with it — sensors, candidates, contribution matrix, estimator, the NNLS and the
// weighted least-squares system — so that a difference in the table is a difference of method:
//   hld             Lin et al. 2013, "Interactive lighting design with hierarchical light
//                   representation": coarse-to-fine light sampling with weak-light pruning, a
//                   top-down spatial light hierarchy, and Nelder-Mead on every cut.
//   nnls-threshold  NNLS over all candidates, keep the k strongest, re-fit.
//   greedy          forward selection (OMP-style) by best complement of the positive residual.
//   greedy+refine   greedy, then the coverage method's continuous refinement (same options).
// Every design's `error` is recomputed from its lights through the estimator (design_error).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/column_source.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"
#include "ilp/solver.hpp"
#include "solver/light_configuration.hpp"

namespace ilp::solver::baselines {

// Lin et al.'s own knobs; SolveOptions has no place for them (the paper fixed them for its
// comparison: weak-light threshold 5 %, improvement ratio 1.1).
struct HldOptions {
    double weak_threshold = 0.05;     // prune lights delivering < this fraction of ...
    bool weak_of_total = true;        // ... all lights' irradiance together (false: of the strongest light's)
    double improvement_ratio = 1.1;   // stop when error(previous cut) / error(cut) falls below
    size_t levels = 0;                // coarse levels above the fine grid; 0 = from N_L (~100+ coarse cells)
    size_t evaluations_per_light = 40;  // Nelder-Mead evaluations per light and sweep
    size_t sweeps = 1;                  // light-by-light simplex sweeps per cut
    size_t evaluations_per_cut = 4000;  // bound on a cut's evaluations (large cuts get fewer per light)
};

LightDesign solve_hld(const SensorSet& sensors, const CandidateSet& candidates,
                      const ContributionMatrix& contributions, const ColumnSource& source,
                      const SolveOptions& options, const Progress& progress = {},
                      const HldOptions& hld = {});

LightDesign solve_nnls_threshold(const SensorSet& sensors, const CandidateSet& candidates,
                                 const ContributionMatrix& contributions, const ColumnSource& source,
                                 const SolveOptions& options, const Progress& progress = {});

LightDesign solve_greedy(const SensorSet& sensors, const CandidateSet& candidates,
                         const ContributionMatrix& contributions, const ColumnSource& source,
                         const SolveOptions& options, const Progress& progress = {});

LightDesign solve_greedy_refine(const SensorSet& sensors, const CandidateSet& candidates,
                                const ContributionMatrix& contributions, const ColumnSource& source,
                                const SolveOptions& options, const Progress& progress = {});

// --- shared by the four (baseline_common.cpp) ---

// The input checks of solve(), with the method's name in every message.
void check_baseline_inputs(const std::string& method, const SensorSet& sensors,
                           const CandidateSet& candidates, const ContributionMatrix& contributions,
                           const SolveOptions& options);

// A design with the bookkeeping every method fills the same way.
LightDesign start_design(const std::string& method, const SensorSet& sensors,
                         const CandidateSet& candidates, const ColumnSource& source,
                         const SolveOptions& options);

// Grid lights of a configuration (lights NNLS left at zero flux, to 1e-9 relative, dropped).
std::vector<Light> lights_of(const CandidateSet& candidates, const LightConfiguration& config);

// Removes lights whose largest flux is at most `relative` times the largest of all and re-fits
// the rest. NNLS on float columns leaves a light it has no use for at ~1e-7 of the others rather
// than at exactly zero (measured: a greedy pick superseded by later ones).
LightConfiguration drop_negligible(LeastSquaresSystem& system, const LightConfiguration& config,
                                   double relative = 1e-6);


// The coverage solver's test of one more light: the relative improvement (e_best - e) / e_best
// is at least eps_improv (each method then allows improv_patience misses in a row).
bool improves_enough(double previous_error, double error, double eps_improv);

std::string format_number(double v);

}  // namespace ilp::solver::baselines
