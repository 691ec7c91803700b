// Targets from known lights (the paper's correctness experiment): by linearity, the irradiance
// of a light of flux Φ is Φ times that of a unit-flux light at the same place, per channel.
#include "ilp/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "ilp/estimator.hpp"

namespace ilp {

void apply_ground_truth(const Goal& goal, RadianceEstimator& estimator, SensorSet& sensors, const Vec3* up) {
    if (goal.kind != GoalKind::GroundTruth)
        throw Error(goal.source, 0, "apply_ground_truth needs a ground_truth goal");
    if (goal.lights.empty()) throw Error(goal.source, 0, "a ground_truth goal needs at least one light");
    for (const auto& l : goal.lights)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(l.position[k]) || !(l.flux[k] >= 0) || !std::isfinite(l.flux[k]))
                throw Error(goal.source, 0, "ground-truth light with a non-finite position or a negative flux");

    ColumnSource source(estimator, sensors);

    std::vector<Vec3> lights;
    for (const auto& l : goal.lights) lights.push_back(l.position);
    // Lights that name a luminaire emit through its profile, aimed as the goal says.
    std::vector<LightEmission> emission;
    for (const auto& l : goal.lights) {
        if (l.luminaire < 0) {
            emission.push_back(LightEmission{});
            continue;
        }
        const Luminaire& lu = goal.luminaires.at(size_t(l.luminaire));
        Vec3 aim;
        if (l.aim) aim = *l.aim;
        else if (lu.aim == AimRule::Down && up) aim = *up * -1.0f;
        else if (lu.aim == AimRule::Down)
            throw Error(goal.source, 0, "apply_ground_truth: a light aimed down needs the scene's up direction");
        else aim = luminaire_aim(lu, Vec3{0, 0, 1});
        emission.push_back(aimed_emission(uint32_t(l.luminaire), aim));
    }
    const bool profiled = std::any_of(goal.lights.begin(), goal.lights.end(),
                                      [](const GroundTruthLight& l) { return l.luminaire >= 0; });
    if (profiled) source = source.with_profiles(luminaire_profiles(goal.luminaires));
    for (Sensor& s : sensors) s.target = Rgb(0.0f);

    // Blocks of sensors bound the buffer (lights x block x 3 floats) for million-sensor goals.
    const size_t block = std::max<size_t>(1, (size_t(1) << 22) / (3 * lights.size()));
    std::vector<float> e;
    for (size_t begin = 0; begin < sensors.size(); begin += block) {
        size_t end = std::min(sensors.size(), begin + block), n = end - begin;
        e.assign(lights.size() * n * 3, 0.0f);
        if (profiled)
            source.emission_columns(lights.data(), emission.data(), lights.size(), begin, end, e.data());
        else
            source.columns(lights.data(), lights.size(), begin, end, e.data());
        for (size_t l = 0; l < lights.size(); ++l)
            for (size_t i = 0; i < n; ++i)
                for (int c = 0; c < 3; ++c)
                    sensors[begin + i].target[c] += goal.lights[l].flux[c] * e[(l * n + i) * 3 + size_t(c)];
    }
    bool lit = false;
    for (const Sensor& s : sensors) lit = lit || s.target.r > 0 || s.target.g > 0 || s.target.b > 0;
    if (!lit)
        throw Error(goal.source, 0,
                    "lights: the " + std::to_string(goal.lights.size()) +
                        " ground-truth light(s) reach none of the " + std::to_string(sensors.size()) +
                        " sensors (outside the scene's rooms, behind walls, or of zero flux), so there is nothing "
                        "to reproduce; check the light positions against the scene's coordinates");
}

}  // namespace ilp
