// The final refinement (paper §3.6): the cut's lights leave the grid. Light by light, a 3-D
// Nelder-Mead simplex moves one light while the others stay put; the objective is the error
// of the whole configuration after a nested NNLS on the emittance, with the moving light's
// contribution re-evaluated through the estimator (exact shadow rays) at every step. DESIGN §8
// measured that this carries a 10-light answer from ~6 % to ~1 % in three sweeps. A joint
// Levenberg-Marquardt polish on all positions and fluxes follows, for lights that compensate
// each other (where one-light-at-a-time moves crawl).
#pragma once
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/design.hpp"
#include "ilp/estimator.hpp"
#include "ilp/progress.hpp"
#include "solver/light_configuration.hpp"

namespace ilp::solver {

struct RefineOptions {
    size_t sweeps = 4;                 // light-by-light passes
    size_t evaluations_per_light = 80; // simplex steps per light and sweep
    double min_sweep_gain = 1e-3;      // stop when a sweep improves the error by less (relative)
    size_t joint_iterations = 30;      // Levenberg-Marquardt steps on all lights at once, after the sweeps
};

struct RefineResult {
    std::vector<Light> lights;         // positions and RGB flux after the final joint NNLS
    double error = 0;                  // relative L2 error, %
    std::vector<double> sweep_errors;  // error after each sweep
    size_t estimator_calls = 0;
};

// The estimator must already hold `sensors` (set_sensors). Positions stay admissible
// (CandidateSet::admissible; an inadmissible point scores +inf). Lights whose flux falls to zero
// in every channel are dropped.
RefineResult refine_positions(LeastSquaresSystem& system, const CandidateSet& candidates,
                              RadianceEstimator& estimator, const LightConfiguration& start,
                              const RefineOptions& options, const Progress& progress = {});

}  // namespace ilp::solver
