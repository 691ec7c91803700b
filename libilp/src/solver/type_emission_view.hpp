// The estimator as one luminaire type sees it (shared by the luminaire and requirements solvers).
#pragma once
#include <cstdint>
#include <vector>

#include "ilp/emission.hpp"
#include "ilp/estimator.hpp"

namespace ilp::solver {

// The estimator as seen by one luminaire type: estimate() evaluates unit-flux luminaires of
// that type (profile and aim) at the given positions. The wrapped estimator must hold the
// luminaires' profiles (set_profiles) already.
class TypeEmissionView final : public RadianceEstimator {
public:
    TypeEmissionView(RadianceEstimator& inner, uint32_t profile, Vec3 aim)
        : inner_(&inner), emission_(aimed_emission(profile, aim)) {}
    const EstimatorInfo& info() const override { return inner_->info(); }
    void set_scene(const Scene& scene) override { inner_->set_scene(scene); }
    void set_sensors(const std::vector<SensorPoint>& sensors) override { inner_->set_sensors(sensors); }
    size_t sensor_count() const override { return inner_->sensor_count(); }
    void estimate(const Vec3* lights, size_t light_count, size_t sensor_begin, size_t sensor_end,
                  float* irradiance, float* std_error) override {
        frames_.assign(light_count, emission_);
        inner_->estimate_emission(lights, frames_.data(), light_count, sensor_begin, sensor_end, irradiance,
                                  std_error);
    }

private:
    RadianceEstimator* inner_;
    LightEmission emission_;
    std::vector<LightEmission> frames_;
};

}  // namespace ilp::solver
