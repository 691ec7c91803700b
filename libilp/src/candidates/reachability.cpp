// Reachable sensors (see ilp/reachability.hpp).
#include "ilp/reachability.hpp"

#include "ilp/scene.hpp"

namespace ilp {

ReachableSensors sample_reachable_sensors(const Scene& scene, const Goal& goal, const CandidateOptions& options,
                                          bool keep_unreachable) {
    ReachableSensors out;
    out.kept_unreachable = keep_unreachable;
    SensorSet first = sample_sensors(scene, goal);
    if (!options.admissible_air) {
        out.sampling.regions.assign(goal.regions.size(), RegionSampling{});
        for (const Sensor& s : first) {
            ++out.sampling.regions[s.region].drawn;
            ++out.sampling.regions[s.region].sensors;
        }
        out.sensors = std::move(first);
        return out;
    }
    out.space = build_admissible_space(scene, first, options);
    const AdmissibleSpace& space = out.space;
    if (keep_unreachable) {
        out.sampling.regions.assign(goal.regions.size(), RegionSampling{});
        for (const Sensor& s : first) {
            RegionSampling& r = out.sampling.regions[s.region];
            ++r.drawn;
            ++r.sensors;
            if (!space.faces_admissible(s)) ++r.unreachable;
        }
        out.sensors = std::move(first);
        return out;
    }
    out.sensors = sample_sensors(scene, goal, [&](const Sensor& s) { return space.faces_admissible(s); }, &out.sampling);
    return out;
}

}  // namespace ilp
