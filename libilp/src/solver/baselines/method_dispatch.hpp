// Entry point for the comparison methods, so that ilp::solve (and `ilp solve --method`) can run
// any of them with the same arguments as the coverage method.
#pragma once
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/column_source.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"
#include "ilp/solver.hpp"

namespace ilp::solver {

// "hld", "nnls-threshold", "greedy", "greedy+refine".
const std::vector<std::string>& baseline_methods();
bool is_baseline_method(const std::string& method);

// Runs the baseline named by options.method. Throws ilp::Error for any other name (listing the
// known ones, "coverage" included), and for the same bad inputs solve() refuses.
LightDesign solve_baseline(const SensorSet& sensors, const CandidateSet& candidates,
                           const ContributionMatrix& contributions, const ColumnSource& source,
                           const SolveOptions& options, const Progress& progress = {});

// With exact_lights, every method returns exactly that many lights or says why not: throws
// ilp::Error when `design` has another count.
void check_exact_count(const LightDesign& design, const SolveOptions& options);

}  // namespace ilp::solver
