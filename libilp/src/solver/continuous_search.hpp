// The cut search's moves repeated off the grid, after refinement. The light count and the
// annealed cut are chosen on grid errors, and at the paper's grid spacing those are dominated
// by quantisation (the nearest candidates to known lights already leave 3-7 % on our scenes,
// refined: < 0.5 %). Two things go wrong there: weak lights hugging the goal surface pay off on
// the grid by patching quantisation error, so they take the slot of a real light; and the
// relative improvement per extra light is measured against that floor, so the traversal stops
// too early or too late. Refinement is local and cannot fix either. This stage judges moves by
// the refined error instead:
//   - prune: drop the least valuable light when the refined error rises by less than min_gain;
//   - relocate: drop a light and put a grid candidate that best complements the residual in its
//     place (the annealing mutation), refine, keep if better; the swaps of every light are
//     ranked by their error before refinement and only the most promising are refined;
//   - grow: add the best complement of the refined residual when it improves the refined error
//     by eps_improv (relative) and min_gain (absolute), the traversal's own rule.
#pragma once
#include <cstddef>

#include "solver/complement_search.hpp"
#include "solver/refine.hpp"

namespace ilp::solver {

struct ContinuousSearchOptions {
    double eps_improv = 0.1;       // grow: the relative improvement one more light must bring
    // ... while the error is above target_error, only this much (0 = target off): a design far
    // above the bound (the best any design on the grid can do) is missing lights, not fitting noise.
    double target_error = 0;
    double eps_improv_above_target = 0.02;
    double min_gain = 0.1;         // percentage points a light must be worth (grow and prune)
    double min_relocation_gain = 0.01;  // relative improvement for a relocation to count (and min_gain)
    bool fixed_count = false;      // exact_lights: relocate only
    size_t max_lights = 0;         // 0 = no limit
    size_t patience = 2;           // grow: k + 2, ..., k + patience lights may pay off together
    size_t complements = 3;        // grid complements refined per grow / considered per removed light
    size_t screen = 12;            // complements screened (by their NNLS error) to pick those
    size_t relocations = 6;        // swaps refined per round (the best predicted ones)
    size_t max_trials = 0;         // refinements tried in all; 0 = 4 k + 16
    size_t trial_neighbours = 24;  // a trial moves the lights it added and at most this many
                                   // others: those whose contributions overlap the change most
                                   // (0 = all), so a trial costs O(1), not O(k), refinements
    RefineOptions trial;           // the (cheaper) refinement of every trial
    RefineOptions final_refine;    // the refinement of the answer when it changed
};

struct ContinuousSearchResult {
    RefineResult refined;
    size_t trials = 0, pruned = 0, relocated = 0, grown = 0;
    size_t estimator_calls = 0;    // by the trials (the final refinement not counted)
};

// `start` is a refined configuration (refine_positions / refine_placed); the estimator holds the
// sensors. Never returns a worse error than `start` unless a prune traded at most min_gain.
ContinuousSearchResult continuous_search(LeastSquaresSystem& system, const ComplementSearch& search,
                                         const CandidateSet& candidates, const ColumnSource& source,
                                         RefineResult start, const ContinuousSearchOptions& options,
                                         const Progress& progress = {});

}  // namespace ilp::solver
