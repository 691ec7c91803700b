// The final refinement (paper §3.6): the cut's lights leave the grid. Light by light, a 3-D
// Nelder-Mead simplex moves one light while the others stay put; the objective is the error
// of the whole configuration after a nested NNLS on the emittance, with the moving light's
// contribution re-evaluated through the estimator (exact shadow rays) at every step. docs/method-findings.md:
// measured that this carries a 10-light answer from ~6 % to ~1 % in three sweeps. A joint
// Levenberg-Marquardt polish on all positions and fluxes follows, for lights that compensate
// each other (where one-light-at-a-time moves crawl).
#pragma once
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/design.hpp"
#include "ilp/column_source.hpp"
#include "ilp/progress.hpp"
#include "solver/light_configuration.hpp"

namespace ilp::solver {

class ColumnCache;

struct RefineOptions {
    size_t sweeps = 4;                 // light-by-light passes
    size_t evaluations_per_light = 80; // simplex steps per light and sweep
    double min_sweep_gain = 1e-3;      // stop when a sweep improves the error by less (relative)
    size_t joint_iterations = 30;      // Levenberg-Marquardt steps on all lights at once, after the sweeps
    std::vector<size_t> movable;       // lights whose positions the sweeps and the joint step move
                                       // (every flux is refitted); empty = all
    std::vector<std::vector<float>> addend;  // per light of the start (empty, or 3 N_s values): added
                                       // to every estimator evaluation of that light, held fixed
                                       // while it moves (the GI stage: a light's indirect part);
                                       // results are clamped at 0; empty = none
    ColumnCache* columns = nullptr;    // columns kept by position between evaluations (same values;
                                       // used for lights without an addend); null: none
    bool screen = true;                // the simplex screens its trial points with an incremental NNLS of
                                       // the moving light and solves the full NNLS only where that does
                                       // not settle a comparison (the same moves; false: every point solved)
};

// Lights off the grid with their contribution columns (as the estimator computed them), so that
// a stage after refinement can move, add or remove one light without re-evaluating the others.
struct PlacedLights {
    std::vector<Vec3> position;
    std::vector<int64_t> candidate;          // grid candidate, -1 once moved off the grid
    std::vector<std::vector<float>> column;  // 3 N_s values each, interleaved like a matrix column
    size_t size() const { return position.size(); }
    void add(Vec3 p, int64_t c, std::vector<float> col) {
        position.push_back(p);
        candidate.push_back(c);
        column.push_back(std::move(col));
    }
    void erase(size_t l) {
        position.erase(position.begin() + std::ptrdiff_t(l));
        candidate.erase(candidate.begin() + std::ptrdiff_t(l));
        column.erase(column.begin() + std::ptrdiff_t(l));
    }
};

// The grid lights `lights` as placed lights (columns copied from the matrix).
PlacedLights placed_from_grid(const LeastSquaresSystem& system, const CandidateSet& candidates,
                              const std::vector<uint32_t>& lights);

struct RefineResult {
    std::vector<Light> lights;         // positions and RGB flux after the final joint NNLS
    double error = 0;                  // relative L2 error, %
    std::vector<double> sweep_errors;  // error after each sweep
    size_t estimator_calls = 0;
    size_t screened_trials = 0;        // simplex points bracketed by the incremental NNLS (RefineOptions::screen)
    size_t exact_trials = 0;           // ... and full NNLS solves of screened points (where a bracket did not settle)
    PlacedLights placed;               // the same lights as `lights`, same order, with their columns
    std::vector<Rgb3> flux;            // ... and their presence factors
};

// The estimator must already hold `sensors` (set_sensors). Positions stay admissible
// (CandidateSet::admissible; an inadmissible point scores +inf). Lights whose flux falls to zero
// in every channel are dropped.
RefineResult refine_positions(LeastSquaresSystem& system, const CandidateSet& candidates,
                              const ColumnSource& source, const LightConfiguration& start,
                              const RefineOptions& options, const Progress& progress = {});

// The same from lights already off the grid (any admissible positions with their columns).
RefineResult refine_placed(LeastSquaresSystem& system, const CandidateSet& candidates,
                           const ColumnSource& source, PlacedLights start, const RefineOptions& options,
                           const Progress& progress = {});

// NNLS presence factors and error (%) of placed lights, from their columns (no estimator call).
double fit_placed(const LeastSquaresSystem& system, const PlacedLights& lights, std::vector<Rgb3>& a);

// For every light: the error (%) of the others alone, re-fitted (what the light is worth).
std::vector<double> removal_errors(const LeastSquaresSystem& system, const PlacedLights& lights);

}  // namespace ilp::solver
