#include "solver/initial_configuration.hpp"

#include <algorithm>

#include "solver/complement_search.hpp"

namespace ilp::solver {

LightConfiguration initial_configuration(LeastSquaresSystem& system, double threshold,
                                         NnlsReport* report, const Progress& progress, SparseSolution* full) {
    SparseSolution s = nnls_all(system, {}, report, progress);
    if (full) *full = s;
    double amax = 0;
    for (auto& a : s.a) amax = std::max({amax, a[0], a[1], a[2]});
    LightConfiguration kept;
    for (size_t k = 0; k < s.index.size(); ++k)
        if (std::max({s.a[k][0], s.a[k][1], s.a[k][2]}) > threshold * amax) {
            kept.lights.push_back(s.index[k]);
            kept.a.push_back(s.a[k]);
        }
    if (kept.lights.empty()) return kept;
    return fit_configuration(system, kept.lights, &kept);
}

LightConfiguration grow_configuration(LeastSquaresSystem& system, const ComplementSearch& search,
                                      LightConfiguration config, size_t count) {
    while (config.lights.size() < count && config.lights.size() < system.candidates()) {
        std::vector<uint32_t> exclude = config.lights;
        std::sort(exclude.begin(), exclude.end());
        std::vector<uint32_t> r = search.query(system.residual(config.lights, config.a), 1, exclude);
        if (r.empty()) break;
        std::vector<uint32_t> lights = config.lights;
        lights.push_back(r[0]);
        config = fit_configuration(system, lights, &config);
    }
    return config;
}

}  // namespace ilp::solver
