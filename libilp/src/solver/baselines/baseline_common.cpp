#include <algorithm>
#include <cmath>
#include <sstream>

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"

namespace ilp::solver::baselines {

std::string format_number(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

void check_baseline_inputs(const std::string& method, const SensorSet& sensors,
                           const CandidateSet& candidates, const ContributionMatrix& m,
                           const SolveOptions& o) {
    const std::string who = "solve (" + method + "): ";
    if (!(o.eps_improv >= 0 && o.eps_improv < 1))
        throw Error(who + "eps_improv must be in [0, 1), got " + format_number(o.eps_improv));
    if (o.exact_lights > 0 && o.max_lights > 0 && o.exact_lights > o.max_lights)
        throw Error(who + "exact_lights (" + std::to_string(o.exact_lights) + ") exceeds max_lights (" +
                    std::to_string(o.max_lights) + ")");
    if (sensors.empty()) throw Error(who + "the goal has no sensors");
    if (candidates.size() == 0) throw Error(who + "there are no candidate lights");
    if (m.sensors() != sensors.size() || m.candidates() != candidates.size())
        throw Error(who + "the contribution matrix is " + std::to_string(m.candidates()) + " candidates x " +
                    std::to_string(m.sensors()) + " sensors, but there are " + std::to_string(candidates.size()) +
                    " candidates and " + std::to_string(sensors.size()) + " sensors");
    if (o.exact_lights > candidates.size())
        throw Error(who + "exact_lights " + std::to_string(o.exact_lights) + " exceeds the " +
                    std::to_string(candidates.size()) + " candidates");
    bool any = false;
    for (size_t i = 0; i < sensors.size(); ++i) {
        const Sensor& s = sensors[i];
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(s.target[c]) || s.target[c] < 0)
                throw Error(who + "sensor " + std::to_string(i) + " (region " + std::to_string(s.region) +
                            ") has an invalid target " + format_number(s.target[c]));
            any |= s.target[c] > 0 && s.weight > 0;
        }
        if (!std::isfinite(s.weight) || s.weight < 0)
            throw Error(who + "sensor " + std::to_string(i) + " has an invalid weight " + format_number(s.weight));
    }
    if (!any) throw Error(who + "every target is zero (or has zero weight): there is nothing to light");
}

LightDesign start_design(const std::string& method, const SensorSet& sensors, const CandidateSet& candidates,
                         const ColumnSource& source, const SolveOptions& o) {
    LightDesign d;
    d.method = method;
    d.estimator = source.estimator_info().name;
    d.sensor_count = sensors.size();
    d.candidate_count = candidates.size();
    d.seed = o.seed;
    d.options = {{"method", method},
                 {"eps_improv", format_number(o.eps_improv)},
                 {"improv_patience", std::to_string(o.improv_patience)},
                 {"max_lights", std::to_string(o.max_lights)},
                 {"exact_lights", std::to_string(o.exact_lights)},
                 {"seed", std::to_string(o.seed)}};
    return d;
}

std::vector<Light> lights_of(const CandidateSet& candidates, const LightConfiguration& config) {
    // NNLS leaves a light it has no use for at zero or at rounding noise; either way it is no
    // light (the coverage refinement drops them by the same relative test).
    double amax = 0;
    for (const Rgb3& a : config.a) amax = std::max({amax, a[0], a[1], a[2]});
    std::vector<Light> out;
    for (size_t p = 0; p < config.lights.size(); ++p) {
        const Rgb3& a = config.a[p];
        if (!(std::max({a[0], a[1], a[2]}) > 1e-9 * amax)) continue;
        Light l;
        l.position = candidates.positions()[config.lights[p]];
        l.flux = Rgb(float(a[0]), float(a[1]), float(a[2]));
        l.candidate = config.lights[p];
        out.push_back(l);
    }
    return out;
}

LightConfiguration drop_negligible(LeastSquaresSystem& system, const LightConfiguration& config, double relative) {
    double amax = 0;
    for (const Rgb3& a : config.a) amax = std::max({amax, a[0], a[1], a[2]});
    std::vector<uint32_t> keep;
    for (size_t p = 0; p < config.lights.size(); ++p)
        if (std::max({config.a[p][0], config.a[p][1], config.a[p][2]}) > relative * amax) keep.push_back(config.lights[p]);
    if (keep.size() == config.lights.size() || keep.empty()) return config;
    return fit_configuration(system, keep, &config);
}

bool improves_enough(double previous_error, double error, double eps_improv) {
    if (!(previous_error > 0)) return false;
    return (previous_error - error) / previous_error >= eps_improv;
}

}  // namespace ilp::solver::baselines
