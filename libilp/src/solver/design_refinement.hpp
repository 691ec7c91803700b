// The coverage method's last stage (paper §3.6 and after), shared with the greedy+refine
// baseline so that both get exactly the same continuous refinement: Nelder-Mead on the
// positions (refine_positions), then, with refine_search, the prune / grow / relocate search on
// refined errors (continuous_search), under the same SolveOptions.
#pragma once
#include "ilp/candidates.hpp"
#include "ilp/column_source.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"
#include "ilp/solver.hpp"
#include "solver/complement_search.hpp"
#include "solver/light_configuration.hpp"
#include "solver/refine.hpp"

namespace ilp::solver {

// `start` is a grid configuration; `bound_error` the error (%) of NNLS over every candidate
// (LightDesign::bound_error), which sets the grow rule's target. Sets the estimator's sensors.
RefineResult refine_design(LeastSquaresSystem& system, const ComplementSearch& search,
                           const CandidateSet& candidates, const SensorSet& sensors, const ColumnSource& source,
                           const LightConfiguration& start, const SolveOptions& options, double bound_error,
                           const Progress& progress = {});

}  // namespace ilp::solver
