// estimator_pathtrace: direct plus indirect irradiance (up to `bounces` Lambertian bounces) of
// unit-flux point lights, by gather paths traced once per sensor and connected to every light of
// a block with shadow rays (see gather_paths.hpp and light_connection.hpp). A light with an
// emission profile (ILP_CAP_EMISSION_PROFILES) weights each connection, the sensor's and every
// path vertex's, by its intensity toward the connected point; a point light cannot be hit by a
// path, so emission enters only there.
//
// Options:
//   bounces=B       path vertices per path, 0..8 (default 2); 0 reproduces estimator_direct
//   samples=N       gather paths per sensor, 1..65536 (default 64)
//   seed=S          sensor i's paths depend on (S, i) only (default 1)
//   threads=T       worker threads, 0 = all hardware threads (default 0); never changes results
//   max_cache_mb=M  bound on the cached path vertices (default 1024); above it the same paths
//                   are re-traced for every block instead (identical results, slower)
//   light_paths=M   light-side first bounce (default 0 = off): M rays from every light land on
//                   surfaces, and each sensor connects to them; combined with the gather paths'
//                   first bounce by the balance heuristic (light_paths.hpp). Unbiased; removes
//                   the noise of a light's bright spot on a nearby ceiling or wall. Costs M shadow
//                   rays per (light, sensor): meant for a few lights, not a candidate matrix.
//   light_radius=r  near-light treatment (default 0): a path vertex closer than r to a light
//                   is treated as if it were at distance r. 0 keeps the estimator unbiased; its
//                   variance then grows without bound as lights approach surfaces (the 1/d^2 of
//                   the connection), which the reported std_error shows. r > 0 trades that
//                   variance for a bias confined to surfaces within r of a light. The exact
//                   direct term at the sensor is never clamped. Measured on the demo apartment
//                   (lights 0.3 m under the ceiling, N=16, vs a 4096-path reference): r <= 0.25
//                   changes nothing, r = 0.5 lowers the known lights' error from 32 % to 21 %.
//
// Set ILP_PATHTRACE_STATS=1 in the environment to log vertex and shadow-ray counts to stderr.
#include <algorithm>
#include <atomic>
#include <limits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "embree_scene.hpp"
#include "gather_paths.hpp"
#include "ilp/plugin.hpp"
#include "light_connection.hpp"
#include "thread_pool.hpp"

namespace ilp::pathtrace {
namespace {

bool stats_enabled() {
    const char* v = std::getenv("ILP_PATHTRACE_STATS");
    return v && *v && std::string(v) != "0";
}

// Lights sorted along a Morton curve over their bounding box, so that the lights sharing a ray
// packet are near each other (measured 1.2-1.3x faster than the host's order).
std::vector<uint32_t> spatial_order(const float* lights, size_t count) {
    std::vector<uint32_t> order(count);
    for (size_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(i);
    if (count <= 8) return order;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], lights[3 * i + c]);
            hi[c] = std::max(hi[c], lights[3 * i + c]);
        }
    auto spread = [](uint64_t x) {  // 21 bits -> every third bit of 63
        x &= 0x1FFFFF;
        x = (x | x << 32) & 0x1F00000000FFFFull;
        x = (x | x << 16) & 0x1F0000FF0000FFull;
        x = (x | x << 8) & 0x100F00F00F00F00Full;
        x = (x | x << 4) & 0x10C30C30C30C30C3ull;
        x = (x | x << 2) & 0x1249249249249249ull;
        return x;
    };
    std::vector<uint64_t> code(count);
    for (size_t i = 0; i < count; ++i) {
        uint64_t m = 0;
        for (int c = 0; c < 3; ++c) {
            float extent = hi[c] - lo[c];
            float t = extent > 0 ? (lights[3 * i + c] - lo[c]) / extent : 0.0f;
            m |= spread(static_cast<uint64_t>(t * 2097151.0f)) << c;
        }
        code[i] = m;
    }
    // Ties keep the host's order, so the permutation is a function of the block alone.
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });
    return order;
}

}  // namespace

class PathtraceEstimator : public plugin::Estimator {
public:
    explicit PathtraceEstimator(plugin::Options& options) {
        settings_.bounces = static_cast<uint32_t>(options.get_int("bounces", 2, 0, kMaxBounces));
        settings_.samples = static_cast<uint32_t>(options.get_int("samples", 64, 1, 65536));
        settings_.seed = static_cast<uint64_t>(
            options.get_int("seed", 1, std::numeric_limits<long long>::min(),
                            std::numeric_limits<long long>::max()));
        long long threads = options.get_int("threads", 0, 0, 1024);
        threads_ = threads > 0 ? static_cast<unsigned>(threads)
                               : std::max(1u, std::thread::hardware_concurrency());
        max_cache_bytes_ =
            static_cast<size_t>(options.get_int("max_cache_mb", 1024, 0, 1 << 24)) << 20;
        light_paths_ = static_cast<uint32_t>(options.get_int("light_paths", 0, 0, 1 << 20));
        double radius = options.get_double("light_radius", 0.0, 0.0, 1e18);
        min_distance2_ = static_cast<float>(radius * radius);
        stats_ = stats_enabled();
        pool_ = std::make_unique<ThreadPool>(threads_);
    }

    static std::string describe() {
        return "Embree " RTC_VERSION_STRING " (rtcIntersect1 gather paths, rtcOccluded8 connections); "
               "options: bounces=0..8 (2), samples=1..65536 (64), seed (1), threads (0 = all), "
               "max_cache_mb (1024), light_radius (0 = unbiased), light_paths (0 = off)";
    }

    void set_scene(const ilp_scene_desc& desc) override {
        scene_.reset();
        scene_ = std::make_unique<EmbreeScene>(desc, threads_);
        if (!sensors_.empty()) build_cache();
    }

    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        for (size_t i = 0; i < count; ++i) {
            const ilp_sensor_desc& s = sensors[i];
            float nn = s.normal[0] * s.normal[0] + s.normal[1] * s.normal[1] +
                       s.normal[2] * s.normal[2];
            bool finite = std::isfinite(s.position[0]) && std::isfinite(s.position[1]) &&
                          std::isfinite(s.position[2]) && std::isfinite(nn);
            if (!finite || std::fabs(nn - 1.0f) > 1e-3f)
                throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                      "set_sensors: sensor " + std::to_string(i) +
                                          " has a non-finite position or a non-unit normal");
        }
        sensors_.assign(sensors, sensors + count);
        if (scene_) build_cache();
    }

    void estimate(const ilp_estimate_args& args) override {
        if (!scene_)
            throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT, "estimate: set_scene was not called");
        if (args.sensor_end > sensors_.size())
            throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                  "estimate: sensor range [" + std::to_string(args.sensor_begin) +
                                      ", " + std::to_string(args.sensor_end) + ") past the " +
                                      std::to_string(sensors_.size()) + " sensors set");
        for (size_t l = 0; l < 3 * args.light_count; ++l)
            if (!std::isfinite(args.lights[l]))
                throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                      "estimate: light " + std::to_string(l / 3) +
                                          " has a non-finite position");
        const ilp_light_emission* emission = plugin::emission_of(args);
        if (emission)
            for (size_t l = 0; l < args.light_count; ++l) profiles_.check(emission[l], l);
        const size_t block_sensors = args.sensor_end - args.sensor_begin;
        // The host may cancel a long call (ilp_host_callbacks): every light's paths and every
        // sensor's connections first ask; the pool stops at the first Failure and rethrows it.
        const plugin::Host host(args);
        const std::vector<uint32_t> order = spatial_order(args.lights, args.light_count);
        std::vector<uint64_t> rays(threads_, 0);
        std::vector<std::vector<PathVertex>> scratch(cached_ ? 0 : threads_);
        // The light-side first bounce: M paths from every light of the block.
        std::vector<std::vector<LightSample>> light_samples(light_paths_ > 0 && settings_.bounces > 0 ? args.light_count : 0);
        if (!light_samples.empty())
            pool_->run(args.light_count, [&](size_t l, unsigned) {
                host.check_cancelled();
                // A light with an emission profile has no light-side strategy (light_connection.cpp).
                if (emission && emission[l].profile != ILP_ISOTROPIC) return;
                trace_light_paths(*scene_, args.lights + 3 * l, settings_.seed, light_paths_, light_samples[l]);
            });
        pool_->run(block_sensors, [&](size_t k, unsigned worker) {
            host.check_cancelled();
            const size_t s = args.sensor_begin + k;
            const std::vector<PathVertex>* vertices;
            if (cached_) {
                vertices = &cache_[s];
            } else {
                scratch[worker].clear();
                trace_gather_paths(*scene_, sensors_[s], s, settings_, scratch[worker]);
                vertices = &scratch[worker];
            }
            ConnectionTask task;
            task.lights = args.lights;
            task.light_count = args.light_count;
            task.order = order.data();
            task.emission = emission;
            task.profiles = &profiles_;
            task.samples = settings_.samples;
            task.min_distance2 = min_distance2_;
            task.light_paths = light_samples.empty() ? 0 : light_paths_;
            task.light_samples = light_samples.empty() ? nullptr : light_samples.data();
            task.irradiance = args.irradiance + 3 * k;
            task.std_error = args.std_error ? args.std_error + 3 * k : nullptr;
            task.stride = 3 * block_sensors;
            rays[worker] += connect_sensor(*scene_, sensors_[s], vertices->data(),
                                           vertices->size(), task);
        });
        if (stats_) {
            uint64_t total = 0;
            for (uint64_t r : rays) total += r;
            std::fprintf(stderr, "pathtrace: estimate lights=%zu sensors=%zu shadow_rays=%llu\n",
                         args.light_count, block_sensors, static_cast<unsigned long long>(total));
        }
    }

    void set_profiles(const ilp_emission_profile* profiles, size_t count) override {
        profiles_.assign(profiles, count);
    }

private:
    // Traces every sensor's paths once; gives up (and re-traces per block instead) when the
    // vertices would exceed max_cache_mb.
    void build_cache() {
        cache_.clear();
        cached_ = false;
        if (settings_.bounces == 0) {
            cache_.resize(sensors_.size());
            cached_ = true;
            return;
        }
        std::vector<std::vector<PathVertex>> cache(sensors_.size());
        std::atomic<size_t> bytes{0};
        std::atomic<bool> overflow{false};
        pool_->run(sensors_.size(), [&](size_t s, unsigned) {
            if (overflow.load(std::memory_order_relaxed)) return;
            trace_gather_paths(*scene_, sensors_[s], s, settings_, cache[s]);
            cache[s].shrink_to_fit();
            size_t b = cache[s].size() * sizeof(PathVertex) + sizeof(cache[s]);
            if (bytes.fetch_add(b) + b > max_cache_bytes_) overflow = true;
        });
        size_t vertex_count = 0;
        for (const auto& c : cache) vertex_count += c.size();
        if (!overflow) {
            cache_ = std::move(cache);
            cached_ = true;
        }
        if (stats_)
            std::fprintf(stderr,
                         "pathtrace: set_sensors sensors=%zu samples=%u bounces=%u vertices=%zu "
                         "(%.2f per path) cache=%s\n",
                         sensors_.size(), settings_.samples, settings_.bounces, vertex_count,
                         sensors_.empty() ? 0.0
                                          : double(vertex_count) / double(sensors_.size()) /
                                                settings_.samples,
                         cached_ ? "yes" : "no (over max_cache_mb, re-tracing per block)");
    }

    GatherSettings settings_;
    plugin::EmissionProfiles profiles_;
    unsigned threads_ = 1;
    size_t max_cache_bytes_ = 0;
    float min_distance2_ = 0.0f;
    uint32_t light_paths_ = 0;
    bool stats_ = false;
    std::unique_ptr<ThreadPool> pool_;
    std::unique_ptr<EmbreeScene> scene_;
    std::vector<ilp_sensor_desc> sensors_;
    std::vector<std::vector<PathVertex>> cache_;
    bool cached_ = false;
};

}  // namespace ilp::pathtrace

ILP_EXPORT_ESTIMATOR(ilp::pathtrace::PathtraceEstimator, "pathtrace", "1.0.0",
                     "Monte Carlo global illumination (Lambertian, up to 8 bounces) via Embree 3",
                     ILP_CAP_GLOBAL_ILLUMINATION | ILP_CAP_STOCHASTIC | ILP_CAP_COLOURED |
                         ILP_CAP_EMISSION_PROFILES)
