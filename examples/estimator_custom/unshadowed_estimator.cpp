// "unshadowed": E = Φ·max(0, n·ω)/(4π d²) with no visibility at all: every wall is glass.
// Useless for real interiors, and that is the point of it as an example: a complete estimator
// plugin in one file, built against the installed SDK, that `ilp check-estimator` reports as
// "shadows: no" and otherwise passes. A starting point for a plugin of your own.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <thread>
#include <vector>

#include <ilp/plugin.hpp>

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

    void estimate(const ilp_estimate_args& args) override {
        if (args.sensor_end > sensors_.size())
            throw ilp::plugin::Failure(ILP_STATUS_INVALID_ARGUMENT, "sensor range past the sensors set");
        const size_t ns = args.sensor_end - args.sensor_begin;
        // Each output entry depends only on (light position, sensor): block tiling and thread
        // count cannot change a single bit, which `ilp check-estimator` verifies.
        auto work = [&](size_t l0, size_t l1) {
            for (size_t l = l0; l < l1; ++l) {
                const float* p = args.lights + 3 * l;
                for (size_t s = 0; s < ns; ++s) {
                    const ilp_sensor_desc& sensor = sensors_[args.sensor_begin + s];
                    const float dx = p[0] - sensor.position[0], dy = p[1] - sensor.position[1],
                                dz = p[2] - sensor.position[2];
                    // Clamped, so that a light on top of a sensor stays finite.
                    const float d2 = std::max(dx * dx + dy * dy + dz * dz, min_distance_ * min_distance_);
                    const float cosine = (sensor.normal[0] * dx + sensor.normal[1] * dy +
                                          sensor.normal[2] * dz) / std::sqrt(d2);
                    const float e = cosine > 0 ? cosine / (4.0f * 3.14159265358979f * d2) : 0.0f;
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
        if (t <= 1) return work(0, n);
        std::vector<std::thread> pool;
        for (size_t i = 0; i < t; ++i) pool.emplace_back(work, n * i / t, n * (i + 1) / t);
        for (auto& th : pool) th.join();
    }

private:
    float min_distance_;
    unsigned threads_;
    std::vector<ilp_sensor_desc> sensors_;
};

}  // namespace

ILP_EXPORT_ESTIMATOR(UnshadowedEstimator, "unshadowed", "1.0.0",
                     "inverse-square with cosine, no visibility (example plugin)", 0)
