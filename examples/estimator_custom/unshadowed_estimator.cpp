// "unshadowed": E = Φ·I·max(0, n·ω)/d² with no visibility at all: every wall is glass. I is the
// light's intensity toward the sensor per unit flux: 1/(4π) for an isotropic light, or the
// light's emission profile for a luminaire (ILP_CAP_EMISSION_PROFILES).
// Useless for real interiors, and that is the point of it as an example: a complete estimator
// plugin in one file, built against the installed SDK, that `ilp check-estimator` reports as
// "shadows: no" and otherwise passes, luminaire checks included. A starting point for a plugin
// of your own.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <thread>
#include <vector>

#include <ilp/plugin.hpp>
#include <ilp/plugin_emission.hpp>  // luminaires: the profiles' copy and lookup

namespace {

class UnshadowedEstimator : public ilp::plugin::Estimator {
public:
    // Every option is read here; the SDK refuses any key not read (a typo is an error).
    explicit UnshadowedEstimator(ilp::plugin::Options& options)
        : min_distance_(static_cast<float>(options.get_double("min_distance", 1e-3, 0.0, 1e3))),
          threads_(static_cast<unsigned>(options.get_int("threads", 0, 0, 1024))) {
        if (threads_ == 0) threads_ = std::max(1u, std::thread::hardware_concurrency());
    }

    // No geometry is needed, but the scene is still validated: set_scene is where a plugin
    // builds its acceleration structure and reports a scene it cannot handle.
    void set_scene(const ilp_scene_desc& scene) override {
        if (scene.vertex_count && !scene.positions)
            throw ilp::plugin::Failure(ILP_STATUS_INVALID_ARGUMENT, "scene without positions");
    }

    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        sensors_.assign(sensors, sensors + count);
    }

    // Luminaires: the host's tables live only for this call, so keep a copy (assign() also
    // checks them). Called again, it replaces the list.
    void set_profiles(const ilp_emission_profile* profiles, size_t count) override {
        profiles_.assign(profiles, count);
    }

    void estimate(const ilp_estimate_args& args) override {
        if (args.sensor_end > sensors_.size())
            throw ilp::plugin::Failure(ILP_STATUS_INVALID_ARGUMENT, "sensor range past the sensors set");
        const size_t ns = args.sensor_end - args.sensor_begin;
        // Per light, a profile index and frame, or NULL when every light is isotropic (and on a
        // host older than the field). Check the records before using them.
        const ilp_light_emission* emission = ilp::plugin::emission_of(args);
        if (emission)
            for (size_t l = 0; l < args.light_count; ++l) profiles_.check(emission[l], l);
        // The host may cancel a long call (a large block): ask before every light, from any
        // thread; on an older host, or when the host passed no callbacks, it never says stop.
        const ilp::plugin::Host host(args);
        std::atomic<bool> stop{false};
        // Each output entry depends only on (light position, sensor): block tiling and thread
        // count cannot change a single bit, which `ilp check-estimator` verifies.
        auto work = [&](size_t l0, size_t l1) {
            for (size_t l = l0; l < l1; ++l) {
                if (stop.load(std::memory_order_relaxed) || host.cancelled()) {
                    stop.store(true, std::memory_order_relaxed);
                    return;
                }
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
            }
        };
        const size_t n = args.light_count;
        const size_t t = std::min<size_t>(threads_, std::max<size_t>(1, n / 16));
        if (t <= 1) {
            work(0, n);
        } else {
            std::vector<std::thread> pool;
            for (size_t i = 0; i < t; ++i) pool.emplace_back(work, n * i / t, n * (i + 1) / t);
            for (auto& th : pool) th.join();
        }
        // Outputs of a cancelled call are discarded by the host: returning early is enough.
        if (stop.load()) throw ilp::plugin::Failure(ILP_STATUS_CANCELLED, "cancelled by the host");
    }

private:
    float min_distance_;
    unsigned threads_;
    std::vector<ilp_sensor_desc> sensors_;
    ilp::plugin::EmissionProfiles profiles_;
};

}  // namespace

ILP_EXPORT_ESTIMATOR(UnshadowedEstimator, "unshadowed", "1.0.0",
                     "inverse-square with cosine, no visibility (example plugin)", ILP_CAP_EMISSION_PROFILES)
