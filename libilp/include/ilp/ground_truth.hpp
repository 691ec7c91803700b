// The paper's correctness experiment: targets produced by known lights through an estimator.
#pragma once
#include "ilp/export.hpp"
#include "ilp/goal.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class RadianceEstimator;

// Sets every sensor's target to the irradiance of goal.lights (the estimator must already know
// the scene). Lights that name a luminaire emit through its profile (the estimator then needs
// emission profiles); `up` (the scene's, unit) resolves an aim "down" and may be null when no
// light needs it. Throws ilp::Error when the goal is not a ground-truth goal.
ILP_API void apply_ground_truth(const Goal& goal, RadianceEstimator& estimator, SensorSet& sensors,
                        const Vec3* up = nullptr);

}  // namespace ilp
