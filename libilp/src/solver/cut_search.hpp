// The optimal cut (paper §3.5): the light tree is traversed top-down (1, 2, 3, ... lights); cuts
// whose tree error is at most eps_opt are optimised by simulated annealing, and the traversal
// stops when improv_patience consecutive cuts each improve the best optimised error by less than
// eps_improv (relative); the answer is the last cut that did improve by eps_improv.
#pragma once
#include <cstdint>
#include <vector>

#include "ilp/progress.hpp"
#include "ilp/solver.hpp"
#include "solver/complement_search.hpp"
#include "solver/light_configuration.hpp"

namespace ilp::solver {

struct AnnealingOptions {
    size_t iterations = 1000;
    size_t mutation_candidates = 12;
    size_t patience = 200;     // stop after this many iterations without a new best
    uint64_t seed = 1;
};

struct AnnealingResult {
    LightConfiguration best;
    std::vector<double> convergence;  // best error (%) after each iteration
    size_t evaluations = 0;           // distinct configurations fitted
};

// Simulated annealing on the discrete light positions of one cut, with a nested NNLS on the
// presence factors. Mutation: drop a random light, re-fit the rest, and replace it by one of the
// m candidates that best complement the positive residual (chosen uniformly). Metropolis
// acceptance on the error in %, temperature T_i = T0 (T1/T0)^(i/N) with T0 = 5 % and
// T1 = 0.05 % of the starting error: early on a 5 % relative worsening is accepted with
// probability 1/e, at the end practically only improvements.
AnnealingResult anneal_cut(LeastSquaresSystem& system, const ComplementSearch& search,
                           const LightConfiguration& start, const AnnealingOptions& options,
                           const Progress& progress = {}, double progress_begin = 0,
                           double progress_end = 1);

struct CutOutcome {
    size_t light_count = 0;
    double tree_error = 0;
    bool annealed = false;
    AnnealingResult annealing;  // valid when annealed
};

struct CutSearchResult {
    std::vector<CutOutcome> cuts;   // every tree level, by light count ascending
    LightConfiguration best;        // the chosen configuration
    size_t chosen_light_count = 0;
};

// `levels[k - 1]` has k lights. Honours max_lights, exact_lights, eps_opt, eps_improv. When no
// cut is within eps_opt (an unreachable goal), the cuts within 10 % of the lowest tree error are
// the ones optimised, so a hard goal still gets an answer instead of an error.
CutSearchResult search_cuts(LeastSquaresSystem& system, const ComplementSearch& search,
                            const std::vector<LightConfiguration>& levels,
                            const SolveOptions& options, const AnnealingOptions& annealing,
                            const Progress& progress = {});

}  // namespace ilp::solver
