// The coverage solve started from a previous design instead of the light tree and the cut
// search (ilp::Session re-solves an edited goal this way): the previous lights keep their places,
// their fluxes are re-fitted to the new targets, and the continuous refinement and the search on
// refined errors (prune / grow / relocate) take it from there. The bound is the same NNLS over
// every candidate as a cold solve's, warm-started from the previous optimum's working set.
#pragma once
#include <cstdint>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/column_source.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"
#include "ilp/solver.hpp"

namespace ilp::solver {

// The cold coverage solve (ilp::solve with options.method "coverage"), also handing back the
// candidates of the bound's NNLS optimum (a later warm start's working set).
LightDesign solve_coverage(const SensorSet& sensors, const CandidateSet& candidates,
                           const ContributionMatrix& contributions, const ColumnSource& source,
                           const SolveOptions& options, const Progress& progress,
                           std::vector<uint32_t>* bound_set);

// From `previous` (lights of an earlier design at the same sensors and candidates; an
// inadmissible one is dropped), with the shortened refinement (LocalRefinement) moving the lights
// that light the sensors marked in `changed` (one flag per sensor; empty: all lights move). `bound_set` is the earlier bound's working set on entry (may be
// empty) and this one's on exit. Throws ilp::Error as solve() does, and when no previous light
// is left to start from.
LightDesign solve_warm(const SensorSet& sensors, const CandidateSet& candidates,
                       const ContributionMatrix& contributions, const ColumnSource& source,
                       const std::vector<Light>& previous, const std::vector<char>& changed,
                       const SolveOptions& options, const Progress& progress, std::vector<uint32_t>& bound_set);

}  // namespace ilp::solver
