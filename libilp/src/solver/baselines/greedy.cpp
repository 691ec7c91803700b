// greedy: forward selection in the spirit of orthogonal matching pursuit, with the non-negative
// twist the problem needs. Each step adds the candidate whose per-channel-normalised contribution
// best matches the positive part of the residual (the same findSimilarContribution query the
// coverage tree uses), then re-fits every presence factor by NNLS. docs/method-findings.md: measured at
// 20.5 % with 10 lights on an apartment where the coverage tree reached 6.4 %: a greedy choice is
// never revisited, so an early light placed to serve two rooms through a door stays.
#include <algorithm>
#include <chrono>

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"
#include "solver/complement_search.hpp"

namespace ilp::solver::baselines {

LightDesign solve_greedy(const SensorSet& sensors, const CandidateSet& candidates,
                         const ContributionMatrix& contributions, RadianceEstimator& estimator,
                         const SolveOptions& options, const Progress& progress) {
    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
    const auto t0 = Clock::now();
    check_baseline_inputs("greedy", sensors, candidates, contributions, options);
    LightDesign design = start_design("greedy", sensors, candidates, estimator, options);

    LeastSquaresSystem system(contributions, sensors, options.threads, progress);
    ComplementSearchOptions so;  // exact scan: a few dozen queries, no basis worth building
    so.threads = options.threads;
    ComplementSearch search(system, so);
    const double t_system = since(t0);
    const auto t1 = Clock::now();

    size_t cap = candidates.size();
    if (options.max_lights > 0) cap = std::min(cap, options.max_lights);
    if (options.exact_lights > 0) cap = options.exact_lights;

    LightConfiguration current;
    current.error = 100.0;  // no light: the whole goal is missing
    while (current.lights.size() < cap) {
        progress.check();
        std::vector<uint32_t> exclude = current.lights;
        std::sort(exclude.begin(), exclude.end());
        const std::vector<float> residual =
            current.lights.empty() ? system.target() : system.residual(current.lights, current.a);
        const std::vector<uint32_t> best = search.query(residual, 1, exclude);
        if (best.empty()) break;
        std::vector<uint32_t> lights = current.lights;
        lights.push_back(best[0]);
        LightConfiguration next = fit_configuration(system, lights, &current);

        CutRecord record;
        record.light_count = next.lights.size();
        record.tree_error = next.error;
        record.lights = lights_of(candidates, next);
        design.cuts.push_back(std::move(record));

        // k = 1 is always taken (like the coverage solver's first optimised cut); after that a
        // light must earn its place by eps_improv unless the count is prescribed.
        const bool take = current.lights.empty() || options.exact_lights > 0 ||
                          improves_enough(current.error, next.error, options.eps_improv);
        if (!take) break;
        current = std::move(next);
        progress.report("greedy", double(current.lights.size()) / double(cap));
        if (current.error <= 0) break;
    }
    if (current.lights.empty())
        throw Error("solve (greedy): no candidate light brings the result closer to the goal");
    if (options.exact_lights > 0 && current.lights.size() < options.exact_lights)
        throw Error("solve (greedy): only " + std::to_string(current.lights.size()) +
                    " candidates add light where the goal needs it; exact_lights " +
                    std::to_string(options.exact_lights) + " cannot be met");
    const double t_select = since(t1);

    current = drop_negligible(system, current);
    design.lights = lights_of(candidates, current);
    design.initial_light_count = current.lights.size();
    design.error_before_refine = current.error;
    const auto t2 = Clock::now();
    design.error = design_error(sensors, design.lights, estimator);
    design.timings = {{"system", t_system}, {"selection", t_select}, {"error check", since(t2)}, {"total", since(t0)}};
    return design;
}

}  // namespace ilp::solver::baselines
