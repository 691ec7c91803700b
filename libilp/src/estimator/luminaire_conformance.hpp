// The luminaire part of the conformance check (ilp/conformance.hpp), for estimators that
// declare ILP_CAP_EMISSION_PROFILES.
#pragma once
#include <vector>

#include "ilp/conformance.hpp"
#include "ilp/scene.hpp"

namespace ilp::estimator {

// Appends the checks "luminaire: Lambertian downlight", "luminaire: spot cut-off",
// "luminaire: isotropic profile", "luminaire: C-gamma frame" and "luminaire: rotation
// invariance" to `checks`. `scene` is
// the conformance scene (black, y up, nothing near the region x in [-2, 2], z in [-6, -2]);
// the estimator's scene, sensors and profiles are replaced. Never throws: an exception is a
// failed check.
void check_luminaires(RadianceEstimator& estimator, const Scene& scene, double tolerance,
                      std::vector<ConformanceCheck>& checks);

}  // namespace ilp::estimator
