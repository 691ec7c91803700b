// nnls-threshold: the obvious sparse answer. NNLS over every candidate gives P_initial (paper
// §3.3), hundreds of lights biased towards the goal surfaces; keep the k whose contributions are
// strongest and re-fit their presence factors. k is exact_lights (lights the re-fit leaves dark
// give way to the next strongest), or chosen by the coverage solver's rule: k = 1, 2, ... until
// improv_patience counts in a row each improve the best error by less than eps_improv.
// What it lacks is exactly what the light tree adds: the strongest NNLS lights are chosen for a
// fit with all the others present, not for covering the goal on their own.
#include <algorithm>
#include <chrono>
#include <numeric>

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"
#include "solver/nnls.hpp"

namespace ilp::solver::baselines {

LightDesign solve_nnls_threshold(const SensorSet& sensors, const CandidateSet& candidates,
                                 const ContributionMatrix& contributions, const ColumnSource& source,
                                 const SolveOptions& options, const Progress& progress) {
    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
    const auto t0 = Clock::now();
    check_baseline_inputs("nnls-threshold", sensors, candidates, contributions, options);
    LightDesign design = start_design("nnls-threshold", sensors, candidates, source, options);

    LeastSquaresSystem system(contributions, sensors, options.threads, progress);
    NnlsReport report;
    const SparseSolution all = nnls_all(system, {}, &report, progress);
    const double t_nnls = since(t0);
    const auto t1 = Clock::now();

    // Strength = weighted L2 norm of the light's actual contribution a_j c_j, summed over
    // channels: what the light brings to the fit, independent of how far it hangs.
    std::vector<std::pair<double, uint32_t>> ranked;
    for (size_t p = 0; p < all.index.size(); ++p) {
        const Rgb3& n = system.norm(all.index[p]);
        const double s = all.a[p][0] * n[0] + all.a[p][1] * n[1] + all.a[p][2] * n[2];
        if (s > 0) ranked.emplace_back(s, all.index[p]);
    }
    std::sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) {
        return x.first > y.first || (x.first == y.first && x.second < y.second);
    });
    if (ranked.empty())
        throw Error("solve (nnls-threshold): NNLS over all candidates found no light that brings the result closer to the goal");
    design.initial_light_count = ranked.size();

    size_t cap = ranked.size();
    if (options.max_lights > 0) cap = std::min(cap, options.max_lights);
    if (options.exact_lights > 0 && options.exact_lights > ranked.size())
        throw Error("solve (nnls-threshold): exact_lights " + std::to_string(options.exact_lights) +
                    " exceeds the " + std::to_string(ranked.size()) + " lights NNLS over all candidates keeps");

    auto top = [&](size_t k) {
        std::vector<uint32_t> set;
        for (size_t p = 0; p < k; ++p) set.push_back(ranked[p].second);
        return set;
    };
    LightConfiguration chosen;
    if (options.exact_lights > 0) {
        // The k strongest, re-fitted; a light the re-fit leaves without flux (its share taken by
        // the others) gives its place to the next in rank, until k lights carry flux.
        const size_t k = options.exact_lights;
        std::vector<uint32_t> set = top(k);
        size_t next_rank = k;
        while (true) {
            progress.check();
            chosen = fit_configuration(system, set, chosen.lights.empty() ? nullptr : &chosen);
            for (size_t n = chosen.lights.size(); !chosen.lights.empty();) {
                chosen = drop_negligible(system, chosen);
                if (chosen.lights.size() == n) break;
                n = chosen.lights.size();
            }
            double amax = 0;
            for (const Rgb3& a : chosen.a) amax = std::max({amax, a[0], a[1], a[2]});
            if (!(amax > 0)) chosen.lights.clear();
            set = chosen.lights;
            if (set.size() == k) break;
            if (next_rank + (k - set.size()) > ranked.size())
                throw Error("solve (nnls-threshold): exact_lights " + std::to_string(k) + " cannot be met: of the " +
                            std::to_string(ranked.size()) + " lights NNLS over all candidates keeps, at most " +
                            std::to_string(set.size()) + " keep a positive flux when re-fitted together");
            while (set.size() < k) set.push_back(ranked[next_rank++].second);
        }
    } else {
        // The coverage solver's rule with its patience: `improv_patience` counts in a row that
        // each improve the best error by less than eps_improv end the search; the best is kept.
        const size_t patience = std::max<size_t>(1, options.improv_patience);
        chosen = fit_configuration(system, top(1));
        LightConfiguration previous = chosen;
        size_t misses = 0;
        for (size_t k = 2; k <= cap && chosen.error > 0; ++k) {
            progress.check();
            LightConfiguration next = fit_configuration(system, top(k), &previous);
            CutRecord record;
            record.light_count = k;
            record.tree_error = next.error;
            design.cuts.push_back(std::move(record));
            previous = next;
            if (improves_enough(chosen.error, next.error, options.eps_improv)) {
                chosen = std::move(next);
                misses = 0;
            } else if (++misses >= patience) {
                break;
            }
        }
    }
    const double t_select = since(t1);

    chosen = drop_negligible(system, chosen);
    design.lights = lights_of(candidates, chosen);
    design.error_before_refine = chosen.error;
    design.options.emplace_back("nnls_support", std::to_string(ranked.size()));
    design.options.emplace_back("nnls_outer_iterations", std::to_string(report.iterations));
    const auto t2 = Clock::now();
    design.error = design_error(sensors, design.lights, source);
    design.timings = {{"nnls", t_nnls}, {"select", t_select}, {"error check", since(t2)}, {"total", since(t0)}};
    return design;
}

}  // namespace ilp::solver::baselines
