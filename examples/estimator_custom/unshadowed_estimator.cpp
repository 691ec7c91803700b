// "unshadowed": E = Φ·I·max(0, n·ω)/d² with no visibility at all: every wall is glass. I is the
// light's intensity toward the sensor per unit flux: 1/(4π) for an isotropic light, or the
// light's emission profile for a luminaire (ILP_CAP_EMISSION_PROFILES).
// Useless for real interiors, and that is the point of it as an example: a complete estimator
// plugin in one file, built against the installed SDK, that `ilp check-estimator` reports as
// "shadows: no" and otherwise passes, luminaire checks included. A starting point for a plugin
// of your own.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <thread>
#include <vector>

#include <ilp/plugin.hpp>
#include <ilp/plugin_emission.hpp>     // luminaires: the profiles' copy and lookup
#include <ilp/plugin_thread_pool.hpp>  // persistent workers, exceptions and cancellation handled

namespace {

class UnshadowedEstimator : public ilp::plugin::Estimator {
public:
    // Every option is read here; the SDK refuses any key not read (a typo is an error).
    explicit UnshadowedEstimator(ilp::plugin::Options& options)
        : min_distance_(static_cast<float>(options.get_double("min_distance", 1e-3, 0.0, 1e3))),
          pool_(thread_count(options.get_int("threads", 0, 0, 1024))) {}

    // Every descriptor arrives checked by the SDK (ilp/plugin_descriptors.hpp): finite
    // coordinates, indices in range, finite sensors, a sensor range inside the sensors
    // set, finite lights, emission records naming a profile given to set_profiles. A refusal
    // names the field, and this class never sees the call. What is left is the plugin's own
    // work: set_scene is where a real plugin builds its acceleration structure (none here).
    void set_scene(const ilp_scene_desc&) override {}

    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        sensors_.assign(sensors, sensors + count);
    }

    // Luminaires: the host's tables live only for this call, so keep a copy. Called again, it
    // replaces the list.
    void set_profiles(const ilp_emission_profile* profiles, size_t count) override {
        profiles_.assign(profiles, count);
    }

    void estimate(const ilp_estimate_args& args) override {
        const size_t ns = args.sensor_end - args.sensor_begin;
        // Per light, a profile index and frame, or NULL when every light is isotropic (and on a
        // host older than the field).
        const ilp_light_emission* emission = ilp::plugin::emission_of(args);
        // One item per light on the pool. Each output entry depends only on (light position,
        // sensor): block tiling and thread count cannot change a single bit, which
        // `ilp check-estimator` verifies. Given the host, the pool asks before every item
        // whether the host wants the call stopped, and then returns ILP_STATUS_CANCELLED (the
        // host discards the outputs); an exception in any item is rethrown here.
        pool_.run(args.light_count, [&](size_t l, unsigned /*worker*/) {
            const float* p = args.lights + 3 * l;
            for (size_t s = 0; s < ns; ++s) {
                const ilp_sensor_desc& sensor = sensors_[args.sensor_begin + s];
                const float dx = p[0] - sensor.position[0], dy = p[1] - sensor.position[1],
                            dz = p[2] - sensor.position[2];
                // Clamped, so that a light on top of a sensor stays finite.
                const float d2 = std::max(dx * dx + dy * dy + dz * dz, min_distance_ * min_distance_);
                const float cosine = (sensor.normal[0] * dx + sensor.normal[1] * dy +
                                      sensor.normal[2] * dz) / std::sqrt(d2);
                float intensity = 1.0f / (4.0f * 3.14159265358979f);  // isotropic, unit flux
                if (emission && cosine > 0) {
                    const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
                    const float leaving[3] = {-dx / d, -dy / d, -dz / d};  // light -> sensor
                    intensity = profiles_.toward(emission[l], leaving);
                }
                const float e = cosine > 0 ? intensity * cosine / d2 : 0.0f;
                float* out = args.irradiance + (l * ns + s) * 3;
                out[0] = out[1] = out[2] = e;  // grey: no albedo is used
                if (args.std_error) {
                    float* err = args.std_error + (l * ns + s) * 3;
                    err[0] = err[1] = err[2] = 0.0f;  // exact, not a Monte Carlo estimate
                }
            }
        }, ilp::plugin::Host(args));
    }

private:
    static unsigned thread_count(long long option) {
        return option > 0 ? static_cast<unsigned>(option) : std::max(1u, std::thread::hardware_concurrency());
    }

    float min_distance_;
    std::vector<ilp_sensor_desc> sensors_;
    ilp::plugin::EmissionProfiles profiles_;
    ilp::plugin::ThreadPool pool_;  // last: its workers stop before the data they read goes
};

}  // namespace

ILP_EXPORT_ESTIMATOR(UnshadowedEstimator, "unshadowed", "1.0.0",
                     "inverse-square with cosine, no visibility (example plugin)", ILP_CAP_EMISSION_PROFILES)
