// Sensors only where light can arrive: a point of the goal whose measured side opens onto no
// admissible air (the floor under a sofa modelled as a closed box, the inside of a wall slab)
// cannot be lit by any light that can be installed, so it is dropped at sampling and another
// point drawn in its place; the report says how much of each region was unreachable.
#pragma once
#include "ilp/export.hpp"
#include "ilp/admissible_space.hpp"
#include "ilp/candidates.hpp"
#include "ilp/goal.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class Scene;

struct ReachableSensors {
    SensorSet sensors;
    AdmissibleSpace space;          // pass it on as CandidateOptions::space
    SensorSamplingReport sampling;  // per region: points drawn, unreachable, kept
    bool kept_unreachable = false;  // the unreachable points were kept (sampling counts them)
};

// Samples the goal, builds the admissible space for `options` from those sensors, and resamples
// without the unreachable points (or keeps them, counted, when `keep_unreachable`). Ground-truth
// targets are not evaluated here (see apply_ground_truth). With options.admissible_air off,
// every point is kept and counted reachable.
ILP_API ReachableSensors sample_reachable_sensors(const Scene& scene, const Goal& goal, const CandidateOptions& options,
                                          bool keep_unreachable = false);

}  // namespace ilp
