// The estimator conformance check: what `ilp check-estimator` runs, callable from a host
// application or a test suite. It judges an estimator by what the solver relies on, on a tiny
// scene whose answer is known in closed form:
//   - analytic:      unoccluded pairs match E = Φ·max(0, n·ω)/(4π d²) (Φ = 1);
//   - back side:     a sensor facing away from a light gets exactly 0;
//   - occluder:      whether visibility is handled ("shadows: yes/no"); either answer passes,
//                    a mixture (or one that depends on triangle winding) fails;
//   - block tiling:  any split of lights × sensors into blocks gives the same numbers;
//   - determinism:   two instances (and two calls) give the same numbers;
//   - error report:  an unknown option is refused through the ABI with a message, not a crash;
//   - finite output: extreme inputs (a light 0.1 mm from a sensor, grazing, far away) still
//                    give finite, non-negative irradiance and standard error;
//   - luminaires:    for estimators declaring ILP_CAP_EMISSION_PROFILES: a Lambertian downlight
//                    E = I0·cosγ·cosθ/d² (aimed down and tilted), a 30° spot's cut-off (exactly 0
//                    outside the cone), a constant 1/(4π) profile equal to an isotropic light, an
//                    asymmetric profile in the C-gamma frame of emission.hpp, and invariance under
//                    rotating scene, sensors, light and aim together.
// Every surface of the test scene is black (albedo 0), so an estimator with global
// illumination must return exactly the direct light too.
#pragma once
#include "ilp/export.hpp"
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ilp/estimator.hpp"

namespace ilp {

struct ConformanceCheck {
    std::string name;      // short, stable: "analytic", "back side", "occluder", ...
    bool passed = false;
    std::string detail;    // what was compared and the worst number found
};

struct ILP_API ConformanceReport {
    EstimatorInfo info;                 // of the estimator checked (empty name if none was created)
    std::vector<ConformanceCheck> checks;
    bool shadows = false;               // the occluder case found visibility handled
    bool passed() const;                // every check passed (false when there are none)
};

struct ConformanceOptions {
    EstimatorOptions estimator_options;  // passed to every instance created
    double tolerance = 1e-2;             // relative tolerance against the analytic values
};

// Creates estimator instances with the options it is given; throws ilp::Error to refuse them.
using EstimatorFactory = std::function<std::unique_ptr<RadianceEstimator>(const EstimatorOptions&)>;

// Runs every check. Never throws for a misbehaving estimator: each failure is a failed check.
ILP_API ConformanceReport check_estimator(const EstimatorFactory& factory,
                                  const ConformanceOptions& options = {});

// The same for a plugin found by `registry`. Throws ilp::Error (the registry's message, listing
// what was found and refused) when no usable plugin has that name.
ILP_API ConformanceReport check_estimator(const PluginRegistry& registry, const std::string& name,
                                  const ConformanceOptions& options = {});

// The same in a child process (what `ilp check-estimator` runs): plugins are in-process, trusted
// code, so one that crashes, exits or hangs would otherwise end the caller. The child builds
// the registry from `plugin_paths` (plus ILP_PLUGIN_PATH and the default folder) and runs the
// checks; the report gains a failed check when the plugin died of a signal ("survives": "crashed
// with SIGSEGV in estimate()"), ended the process, gave no answer within `time_limit_seconds`
// ("answers": the child is killed), or wrote to standard output ("quiet"). The registry's
// refusals go to `notes`. Throws ilp::Error as check_estimator does.
ILP_API ConformanceReport check_estimator_isolated(const std::vector<std::string>& plugin_paths, const std::string& name,
                                           const ConformanceOptions& options = {}, double time_limit_seconds = 60,
                                           std::vector<std::string>* notes = nullptr);

}  // namespace ilp
