// The column source: contribution columns (irradiance per unit flux, per channel, at every
// sensor of one sensor set) of any light positions, from an estimator. It is what the solver,
// the evaluation of a design and the baselines see of light transport; none of them holds a
// RadianceEstimator. A source is made once per sensor set, and binding the estimator to that set
// (set_sensors, set_profiles) happens here and nowhere else in libilp: a source re-binds its
// estimator only when another source of the same estimator was used in between, so several
// sources (the solve's sensors, a denser check set, a picture's pixels) can share one estimator.
//
// Copies are cheap and share the sensor set. Like the estimator, a source is used from one thread
// at a time, and the estimator must outlive every source made from it. A host that calls the
// estimator's set_sensors() itself while sources of it are alive must call rebind() on the
// source it uses next.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "ilp/emission.hpp"
#include "ilp/estimator.hpp"
#include "ilp/math.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

struct Progress;

class ILP_API ColumnSource {
public:
    ColumnSource(RadianceEstimator& estimator, const SensorSet& sensors);
    ColumnSource(RadianceEstimator& estimator, std::vector<SensorPoint> sensors);

    // The same estimator at other sensors (its own sensor set; the profiles are kept).
    ColumnSource at_sensors(std::vector<SensorPoint> sensors) const;
    // The same sensors with emission profiles for emission_columns() (RadianceEstimator::set_profiles).
    ColumnSource with_profiles(std::vector<EmissionProfile> profiles) const;
    ColumnSource with_profiles(std::shared_ptr<const std::vector<EmissionProfile>> profiles) const;  // shared, not copied
    // The same sensors and profiles, with every light of columns() emitting as `emission` (a
    // luminaire type with its aim) instead of isotropically.
    ColumnSource with_emission(const LightEmission& emission) const;

    size_t sensor_count() const;
    const std::vector<SensorPoint>& sensors() const;
    const EstimatorInfo& estimator_info() const;
    bool global_illumination() const;   // the estimator has ILP_CAP_GLOBAL_ILLUMINATION
    bool has_profiles() const;
    // Throws ilp::Error (naming `what`) unless `sensors` are this source's sensors (positions and
    // normals, in order): what a caller that gets both must check.
    void require_sensors(const SensorSet& sensors, const char* what) const;

    // Columns of `count` unit-flux lights at sensors [sensor_begin, sensor_end) (all sensors in
    // the first form): out[(l * (sensor_end - sensor_begin) + s) * 3 + c], std_error likewise (may
    // be null). Isotropic lights, or the emission given to with_emission().
    void columns(const Vec3* positions, size_t count, float* out, float* std_error = nullptr) const;
    void columns(const Vec3* positions, size_t count, size_t sensor_begin, size_t sensor_end, float* out,
                 float* std_error = nullptr) const;
    std::vector<float> columns(const std::vector<Vec3>& positions) const;
    // The same with each light's own profile and orientation (needs with_profiles()).
    void emission_columns(const Vec3* positions, const LightEmission* emission, size_t count, size_t sensor_begin,
                          size_t sensor_end, float* out, float* std_error = nullptr) const;

    // Cancellation and log inside the estimator's long calls (RadianceEstimator::set_progress),
    // until cleared with nullptr; *progress must stay alive meanwhile.
    void set_progress(const Progress* progress) const;

    // Binds the estimator to this source's sensors (and profiles) now, where it does not hold
    // them already (the column calls do this themselves; this surfaces an estimator's refusal of
    // the sensors or profiles early).
    void bind() const;
    // Binds the estimator again on the next call even where the source believes it still holds
    // its sensors (after the host called set_sensors or set_scene on the estimator itself).
    void rebind() const;

private:
    struct Shared;
    ColumnSource(RadianceEstimator* estimator, std::shared_ptr<const Shared> sensors,
                 std::shared_ptr<const std::vector<EmissionProfile>> profiles, uint64_t profiles_id);

    RadianceEstimator* estimator_;
    std::shared_ptr<const Shared> sensors_;
    std::shared_ptr<const std::vector<EmissionProfile>> profiles_;
    uint64_t profiles_id_ = 0;          // 0: no profiles
    bool fixed_emission_ = false;
    LightEmission emission_{};
};

}  // namespace ilp
