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

// A shortened refinement for a design that is already refined except near an edit (a session's
// warm start): the sweeps move only `movable` lights, at most `sweeps` of them with fewer simplex
// steps, and the search on refined errors tries at most `trials` moves (each moving the lights it
// added and at most `trial_neighbours` others), each and the final polish with one short sweep.
struct LocalRefinement {
    std::vector<size_t> movable;        // light indices of the start; empty = all
    size_t sweeps = 2;
    size_t evaluations_per_light = 30;
    size_t joint_iterations = 10;
    size_t trials = 4;
    size_t trial_neighbours = 8;        // a trial moves what it added and this many overlapping lights
};

// `start` is a grid configuration; `bound_error` the error (%) of NNLS over every candidate
// (LightDesign::bound_error), which sets the grow rule's target. Sets the estimator's sensors.
RefineResult refine_design(LeastSquaresSystem& system, const ComplementSearch& search,
                           const CandidateSet& candidates, const SensorSet& sensors, const ColumnSource& source,
                           const LightConfiguration& start, const SolveOptions& options, double bound_error,
                           const Progress& progress = {});

// From lights already off the grid with their columns, shortened as `local` says.
RefineResult refine_design_local(LeastSquaresSystem& system, const ComplementSearch& search,
                                 const CandidateSet& candidates, const SensorSet& sensors, const ColumnSource& source,
                                 PlacedLights start, const SolveOptions& options, double bound_error,
                                 const LocalRefinement& local, const Progress& progress = {});

}  // namespace ilp::solver
