// greedy: forward selection in the spirit of orthogonal matching pursuit, with the non-negative
// twist the problem needs. Each step adds the candidate whose per-channel-normalised contribution
// best matches the positive part of the residual (the same findSimilarContribution query the
// coverage tree uses), then re-fits every presence factor by NNLS. docs/method-findings.md: measured at
// 20.5 % with 10 lights on an apartment where the coverage tree reached 6.4 %: a greedy choice is
// never revisited, so an early light placed to serve two rooms through a door stays.
// greedy+refine: the same selection followed by the coverage method's continuous refinement
// (design_refinement.hpp), so that a comparison with coverage isolates the tree and cut search.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"
#include "solver/complement_search.hpp"
#include "solver/design_refinement.hpp"
#include "solver/nnls.hpp"

namespace ilp::solver::baselines {

namespace {

// The error (%) of NNLS over every candidate (LightDesign::bound_error), weighted like a design's.
double greedy_bound_error(LeastSquaresSystem& system, const Progress& progress) {
    const SparseSolution full = nnls_all(system, {}, nullptr, progress);
    const std::vector<float> r = system.residual(full.index, full.a);
    const std::vector<float>& y = system.target();
    const std::vector<float>& w = system.weights3();
    double wd = 0, wy = 0;
    for (size_t k = 0; k < r.size(); ++k) {
        wd += double(w[k]) * double(r[k]) * double(r[k]);
        wy += double(w[k]) * double(y[k]) * double(y[k]);
    }
    return wy > 0 ? 100.0 * std::sqrt(wd / wy) : 0.0;
}

// One forward step: the candidate outside `exclude` (sorted) whose contribution best matches the
// positive part of the residual, added to `current`'s lights and every presence factor re-fitted.
// `lights` gets the lights tried (current's and the pick). Nothing when no candidate is left.
std::optional<LightConfiguration> greedy_step(LeastSquaresSystem& system, ComplementSearch& search,
                                              const LightConfiguration& current, const std::vector<uint32_t>& exclude,
                                              std::vector<uint32_t>& lights) {
    const std::vector<float> residual =
        current.lights.empty() ? system.target() : system.residual(current.lights, current.a);
    const std::vector<uint32_t> pick = search.query(residual, 1, exclude);
    if (pick.empty()) return std::nullopt;
    lights = current.lights;
    lights.push_back(pick[0]);
    return fit_configuration(system, lights, &current);
}

void record_greedy_cut(LightDesign& design, const CandidateSet& candidates, const LightConfiguration& c) {
    CutRecord record;
    record.light_count = c.lights.size();
    record.tree_error = c.error;
    record.lights = lights_of(candidates, c);
    design.cuts.push_back(std::move(record));
}

LightDesign greedy_design(const std::string& method, bool refine, const SensorSet& sensors,
                          const CandidateSet& candidates, const ContributionMatrix& contributions,
                          const ColumnSource& source, const SolveOptions& options, const Progress& progress) {
    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
    const auto t0 = Clock::now();
    check_baseline_inputs(method, sensors, candidates, contributions, options);
    LightDesign design = start_design(method, sensors, candidates, source, options);

    LeastSquaresSystem system(contributions, sensors, options.threads, progress);
    ComplementSearchOptions so;  // exact scan: a few dozen queries, no basis worth building
    so.threads = options.threads;
    ComplementSearch search(system, so);
    const double t_system = since(t0);
    const auto t1 = Clock::now();

    size_t cap = candidates.size();
    if (options.max_lights > 0) cap = std::min(cap, options.max_lights);
    const size_t patience = std::max<size_t>(1, options.improv_patience);

    LightConfiguration current, best;
    current.error = 100.0;  // no light: the whole goal is missing
    if (options.exact_lights > 0) {
        // Exactly k lights, each with flux: a pick that NNLS leaves at zero (or that zeroes an
        // earlier pick) is dropped and never offered again, and the selection goes on until k
        // lights carry flux or no candidate is left to try.
        std::vector<uint32_t> rejected;
        const size_t k = options.exact_lights;
        while (current.lights.size() < k) {
            progress.check();
            std::vector<uint32_t> exclude = current.lights;
            exclude.insert(exclude.end(), rejected.begin(), rejected.end());
            std::sort(exclude.begin(), exclude.end());
            if (exclude.size() >= candidates.size()) break;
            std::vector<uint32_t> lights;
            std::optional<LightConfiguration> step = greedy_step(system, search, current, exclude, lights);
            if (!step) break;
            LightConfiguration next = std::move(*step);
            for (size_t n = next.lights.size(); !next.lights.empty();) {  // re-fits can zero another light
                next = drop_negligible(system, next);
                if (next.lights.size() == n) break;
                n = next.lights.size();
            }
            double amax = 0;
            for (const Rgb3& a : next.a) amax = std::max({amax, a[0], a[1], a[2]});
            if (!(amax > 0)) next = current;  // the pick alone and nothing else: no flux anywhere
            for (uint32_t j : lights)
                if (std::find(next.lights.begin(), next.lights.end(), j) == next.lights.end()) rejected.push_back(j);
            if (next.lights == current.lights) continue;
            record_greedy_cut(design, candidates, next);
            current = std::move(next);
            progress.report("greedy", double(current.lights.size()) / double(k));
        }
        if (current.lights.size() < k)
            throw Error("solve (" + method + "): exact_lights " + std::to_string(k) + " cannot be met: only " +
                        std::to_string(current.lights.size()) + " lights keep a positive flux together (" +
                        std::to_string(rejected.size()) +
                        " more candidates were tried and got none: the goal has no use for them)");
        best = current;
    } else {
        // The coverage solver's rule with its patience: a light that improves the best error so
        // far by less than eps_improv does not end the selection at once; `improv_patience`
        // such lights in a row do, and the best prefix is kept (a pair of lights can pay off
        // together where the first alone does not).
        size_t misses = 0;
        while (current.lights.size() < cap) {
            progress.check();
            std::vector<uint32_t> exclude = current.lights;
            std::sort(exclude.begin(), exclude.end());
            std::vector<uint32_t> lights;
            std::optional<LightConfiguration> step = greedy_step(system, search, current, exclude, lights);
            if (!step) break;
            record_greedy_cut(design, candidates, *step);
            current = std::move(*step);
            progress.report("greedy", double(current.lights.size()) / double(cap));
            // k = 1 is always taken (like the coverage solver's first optimised cut).
            if (best.lights.empty() || improves_enough(best.error, current.error, options.eps_improv)) {
                best = current;
                misses = 0;
                if (best.error <= 0) break;
            } else if (++misses >= patience) {
                break;
            }
        }
    }
    if (best.lights.empty())
        throw Error("solve (" + method + "): no candidate light brings the result closer to the goal");
    current = std::move(best);
    const double t_select = since(t1);

    current = drop_negligible(system, current);
    design.initial_light_count = current.lights.size();
    design.error_before_refine = current.error;
    if (!refine) {
        design.lights = lights_of(candidates, current);
        const auto t2 = Clock::now();
        design.error = design_error(sensors, design.lights, source);
        design.timings = {{"system", t_system}, {"selection", t_select}, {"error check", since(t2)}, {"total", since(t0)}};
        return design;
    }
    // The coverage method's own refinement, under the same options (design_refinement.hpp).
    design.options.emplace_back("refine_sweeps", std::to_string(options.refine_sweeps));
    design.options.emplace_back("refine_search", options.refine_search ? "true" : "false");
    design.options.emplace_back("min_light_gain", format_number(options.min_light_gain));
    design.options.emplace_back("bound_ratio", format_number(options.bound_ratio));
    design.options.emplace_back("bound_eps_improv", format_number(options.bound_eps_improv));
    design.options.emplace_back("mutation_candidates", std::to_string(options.mutation_candidates));
    const auto t2 = Clock::now();
    const double bound = greedy_bound_error(system, progress);
    const RefineResult refined =
        refine_design(system, search, candidates, sensors, source, current, options, bound, progress);
    design.lights = refined.lights;
    const double t_refine = since(t2);
    const auto t3 = Clock::now();
    design.error = design_error(sensors, design.lights, source);
    design.timings = {{"system", t_system}, {"selection", t_select}, {"refine", t_refine},
                      {"error check", since(t3)}, {"total", since(t0)}};
    return design;
}

}  // namespace

LightDesign solve_greedy(const SensorSet& sensors, const CandidateSet& candidates,
                         const ContributionMatrix& contributions, const ColumnSource& source,
                         const SolveOptions& options, const Progress& progress) {
    return greedy_design("greedy", false, sensors, candidates, contributions, source, options, progress);
}

LightDesign solve_greedy_refine(const SensorSet& sensors, const CandidateSet& candidates,
                                const ContributionMatrix& contributions, const ColumnSource& source,
                                const SolveOptions& options, const Progress& progress) {
    if (options.refine && options.refine_sweeps == 0)
        throw Error("solve (greedy+refine): refine_sweeps must be at least 1");
    return greedy_design("greedy+refine", options.refine, sensors, candidates, contributions, source, options,
                         progress);
}

}  // namespace ilp::solver::baselines
