#include "solver/baselines/method_dispatch.hpp"

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"

namespace ilp::solver {

const std::vector<std::string>& baseline_methods() {
    static const std::vector<std::string> names = {"hld", "nnls-threshold", "greedy"};
    return names;
}

bool is_baseline_method(const std::string& method) {
    for (const std::string& m : baseline_methods())
        if (m == method) return true;
    return false;
}

LightDesign solve_baseline(const SensorSet& sensors, const CandidateSet& candidates,
                           const ContributionMatrix& contributions, RadianceEstimator& estimator,
                           const SolveOptions& options, const Progress& progress) {
    if (options.method == "hld")
        return baselines::solve_hld(sensors, candidates, contributions, estimator, options, progress);
    if (options.method == "nnls-threshold")
        return baselines::solve_nnls_threshold(sensors, candidates, contributions, estimator, options, progress);
    if (options.method == "greedy")
        return baselines::solve_greedy(sensors, candidates, contributions, estimator, options, progress);
    throw Error("solve: unknown method '" + options.method + "' (known: coverage, hld, nnls-threshold, greedy)");
}

}  // namespace ilp::solver
