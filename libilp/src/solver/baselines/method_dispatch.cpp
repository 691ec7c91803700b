#include "solver/baselines/method_dispatch.hpp"

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"

namespace ilp::solver {

const std::vector<std::string>& baseline_methods() {
    static const std::vector<std::string> names = {"hld", "nnls-threshold", "greedy", "greedy+refine"};
    return names;
}

bool is_baseline_method(const std::string& method) {
    for (const std::string& m : baseline_methods())
        if (m == method) return true;
    return false;
}

namespace {

LightDesign run_baseline(const SensorSet& sensors, const CandidateSet& candidates,
                         const ContributionMatrix& contributions, const ColumnSource& source,
                         const SolveOptions& options, const Progress& progress) {
    if (options.method == "hld") {
        baselines::HldOptions hld;
        hld.weak_threshold = options.hld_weak_threshold;
        return baselines::solve_hld(sensors, candidates, contributions, source, options, progress, hld);
    }
    if (options.method == "nnls-threshold")
        return baselines::solve_nnls_threshold(sensors, candidates, contributions, source, options, progress);
    if (options.method == "greedy")
        return baselines::solve_greedy(sensors, candidates, contributions, source, options, progress);
    if (options.method == "greedy+refine")
        return baselines::solve_greedy_refine(sensors, candidates, contributions, source, options, progress);
    throw Error("solve: unknown method '" + options.method + "' (known: coverage, hld, nnls-threshold, greedy, greedy+refine)");
}

}  // namespace

void check_exact_count(const LightDesign& design, const SolveOptions& options) {
    if (options.exact_lights == 0 || design.lights.size() == options.exact_lights) return;
    throw Error("solve (" + design.method + "): exact_lights " + std::to_string(options.exact_lights) +
                " cannot be met: the design keeps " + std::to_string(design.lights.size()) +
                " lights with flux (the others were left at zero flux: the goal has no use for them)");
}

LightDesign solve_baseline(const SensorSet& sensors, const CandidateSet& candidates,
                           const ContributionMatrix& contributions, const ColumnSource& source,
                           const SolveOptions& options, const Progress& progress) {
    LightDesign d = run_baseline(sensors, candidates, contributions, source, options, progress);
    check_exact_count(d, options);
    return d;
}

}  // namespace ilp::solver
