#include "solver/design_refinement.hpp"

#include <algorithm>

#include "solver/column_cache.hpp"
#include "solver/continuous_search.hpp"

namespace ilp::solver {

namespace {

// Refinement drops a light whose flux falls to zero; with a prescribed count the design must
// keep it. Each missing light is the grid candidate that best complements the refined residual
// (a few tried in turn, as a grow step does), refined with the others; when none keeps a flux
// the design stays short and the caller says so (check_exact_count).
RefineResult restore_count(LeastSquaresSystem& system, const ComplementSearch& search, const CandidateSet& candidates,
                           const ColumnSource& source, RefineResult refined, size_t wanted,
                           const RefineOptions& ro, const Progress& progress) {
    constexpr size_t kTries = 6;
    const size_t n3 = system.n3();
    std::vector<uint32_t> tried;
    while (wanted > 0 && refined.lights.size() < wanted) {
        progress.check();
        const PlacedLights& placed = refined.placed;
        std::vector<float> r = system.target();
        for (size_t l = 0; l < placed.size(); ++l)
            for (size_t k = 0; k < n3; ++k) r[k] -= float(refined.flux[l][k % 3]) * placed.column[l][k];
        std::vector<uint32_t> exclude = tried;
        for (int64_t c : placed.candidate)
            if (c >= 0) exclude.push_back(uint32_t(c));
        std::sort(exclude.begin(), exclude.end());
        exclude.erase(std::unique(exclude.begin(), exclude.end()), exclude.end());
        const std::vector<uint32_t> picks = search.query(r, kTries, exclude);
        bool grown = false;
        for (uint32_t j : picks) {
            tried.push_back(j);
            PlacedLights more = placed;
            more.add(candidates.positions()[j], j, std::vector<float>(system.column(j), system.column(j) + n3));
            RefineResult next = refine_placed(system, candidates, source, std::move(more), ro, progress);
            if (next.lights.size() > refined.lights.size()) {
                refined = std::move(next);
                grown = true;
                break;
            }
        }
        if (!grown) break;
    }
    return refined;
}

// After the first refinement: the search on refined errors (refine_search), then the count.
RefineResult search_refined(LeastSquaresSystem& system, const ComplementSearch& search, const CandidateSet& candidates,
                            const ColumnSource& source, RefineResult refined, const SolveOptions& options,
                            double bound_error, const RefineOptions& ro, const Progress& progress,
                            const LocalRefinement* local = nullptr) {
    if (!options.refine_search)
        return restore_count(system, search, candidates, source, std::move(refined), options.exact_lights, ro,
                             progress);
    // The light count and the cut were chosen on grid errors; judge them again off the grid.
    ContinuousSearchOptions cs;
    cs.eps_improv = options.eps_improv;
    cs.min_gain = options.min_light_gain;
    // Within bound_ratio of the bound, or one percentage point of it where the bound is near
    // zero (more candidates than sensors can fit almost anything; no design needs to).
    cs.eps_improv_above_target = options.bound_eps_improv;
    cs.target_error = options.bound_ratio > 0 ? std::max(options.bound_ratio * bound_error, bound_error + 1.0) : 0.0;
    cs.fixed_count = options.exact_lights > 0;
    cs.max_lights = options.max_lights;
    cs.patience = std::max<size_t>(1, options.improv_patience);
    cs.complements = std::min<size_t>(3, options.mutation_candidates);
    cs.screen = options.mutation_candidates;
    cs.trial.sweeps = 2;
    cs.trial.evaluations_per_light = 40;
    cs.trial.joint_iterations = 10;
    cs.trial.columns = ro.columns;
    cs.final_refine = ro;
    if (local) {
        cs.max_trials = local->trials;
        cs.trial_neighbours = local->trial_neighbours;
        cs.trial.sweeps = 1;
        cs.trial.evaluations_per_light = local->evaluations_per_light;
        cs.trial.joint_iterations = 5;
        cs.final_refine = RefineOptions{};
        cs.final_refine.sweeps = 1;
        cs.final_refine.evaluations_per_light = local->evaluations_per_light;
        cs.final_refine.joint_iterations = local->joint_iterations;
        cs.final_refine.columns = ro.columns;
    }
    ContinuousSearchResult moved = continuous_search(system, search, candidates, source, std::move(refined), cs, progress);
    return restore_count(system, search, candidates, source, std::move(moved.refined), options.exact_lights, ro,
                         progress);
}

}  // namespace

RefineResult refine_design_local(LeastSquaresSystem& system, const ComplementSearch& search,
                                 const CandidateSet& candidates, const SensorSet& sensors, const ColumnSource& source,
                                 PlacedLights start, const SolveOptions& options, double bound_error,
                                 const LocalRefinement& local, const Progress& progress) {
    source.require_sensors(sensors, "refinement");
    ColumnCache columns(system.n3());
    RefineOptions ro;
    ro.columns = &columns;
    ro.sweeps = std::min(options.refine_sweeps, local.sweeps);
    ro.evaluations_per_light = local.evaluations_per_light;
    ro.joint_iterations = local.joint_iterations;
    ro.movable = local.movable;
    RefineResult refined = refine_placed(system, candidates, source, std::move(start), ro, progress);
    ro.movable.clear();  // light indices change from here on
    return search_refined(system, search, candidates, source, std::move(refined), options, bound_error, ro, progress,
                          &local);
}

RefineResult refine_design(LeastSquaresSystem& system, const ComplementSearch& search,
                           const CandidateSet& candidates, const SensorSet& sensors, const ColumnSource& source,
                           const LightConfiguration& start, const SolveOptions& options, double bound_error,
                           const Progress& progress) {
    source.require_sensors(sensors, "refinement");
    ColumnCache columns(system.n3());
    RefineOptions ro;
    ro.columns = &columns;
    ro.sweeps = options.refine_sweeps;
    RefineResult refined = refine_positions(system, candidates, source, start, ro, progress);
    return search_refined(system, search, candidates, source, std::move(refined), options, bound_error, ro, progress);
}

}  // namespace ilp::solver
