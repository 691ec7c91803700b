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
//   seed=S          sensor i's paths depend on (S, i) and its path count only (default 1); what
//                   sensor i reports also depends on the other sensors of its tile (share), and
//                   its path count on the sensor set (adaptive)
//   low_discrepancy=0|1  first-bounce directions from a scrambled Sobol sequence (default 1;
//                   low_discrepancy.hpp), or independent uniforms (0)
//   share=G         sensors per path-sharing tile, 1..64 (default 64): each sensor gathers the
//                   paths of up to G spatial neighbours through a balance heuristic
//                   (path_sharing.hpp). Unbiased; costs one visibility ray per member and path,
//                   once per sensor set. Fewer members where G x samples would pass 8192; 1 with
//                   light_paths or bounces=0. share=1 low_discrepancy=0 is the plain estimator.
//   adaptive=A      extra gather paths, in percent of samples x sensors, for the sensors whose
//                   estimate is noisiest relative to its value (default 50; 0 = off, every sensor
//                   traces `samples`): decided once per sensor set from an independent pilot
//                   against proxy lights (path_allocation.hpp). Unbiased; off with light_paths or
//                   bounces=0. A sensor's value then also depends on the sensor set through its
//                   path count, never on the block or the threads.
//   adaptive_max=F  at most F x samples paths for one sensor, 1..64 (default 4)
//   threads=T       worker threads, 0 = all hardware threads (default 0); never changes results
//   max_cache_mb=M  bound on the cached path vertices (default 1024); above it the same paths
//                   are re-traced for every block instead (identical results, slower)
//   light_paths=M   light-side first bounce (default 0 = off): M rays from every light land on
//                   surfaces, and each sensor connects to them; combined with the gather paths'
//                   first bounce by the balance heuristic (light_paths.hpp). Unbiased; removes
//                   the noise of a light's bright spot on a nearby ceiling or wall. Costs M shadow
//                   rays per (light, sensor): meant for a few lights, not a candidate matrix.
//   light_connections=K  the later bounces' light-side strategy (default 0 = off; needs
//                   light_paths): every gather vertex its path could continue from connects to K
//                   of each light's light-path hits, combined with the gather path's next vertex
//                   by the balance heuristic (light_paths.hpp). Unbiased; removes the noise of a
//                   light's bright spot seen from a wall (the second bounce). Costs K shadow rays
//                   per such vertex and light. 0..16.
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
#include "ilp/plugin_thread_pool.hpp"
#include "light_connection.hpp"
#include "path_allocation.hpp"
#include "spatial_order.hpp"
#include "path_sharing.hpp"

namespace ilp::pathtrace {
namespace {

bool stats_enabled() {
    const char* v = std::getenv("ILP_PATHTRACE_STATS");
    return v && *v && std::string(v) != "0";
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
        light_connections_ =
            static_cast<uint32_t>(options.get_int("light_connections", 0, 0, kMaxLightConnections));
        if (light_connections_ > 0 && light_paths_ == 0)
            throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                  "light_connections needs light_paths (the light samples it connects to)");
        settings_.low_discrepancy = options.get_int("low_discrepancy", 1, 0, 1) != 0;
        share_ = static_cast<uint32_t>(options.get_int("share", kDefaultShare, 1, 64));
        allocation_.extra = double(options.get_int("adaptive", kDefaultAdaptive, 0, 1000)) / 100.0;
        allocation_.max_factor = static_cast<uint32_t>(options.get_int("adaptive_max", 4, 1, 64));
        double radius = options.get_double("light_radius", 0.0, 0.0, 1e18);
        min_distance2_ = static_cast<float>(radius * radius);
        stats_ = stats_enabled();
        pool_ = std::make_unique<plugin::ThreadPool>(threads_);
    }

    static std::string describe() {
        return "Embree " RTC_VERSION_STRING " (rtcIntersect1 gather paths, rtcOccluded8 connections); "
               "options: bounces=0..8 (2), samples=1..65536 (64), seed (1), threads (0 = all), "
               "max_cache_mb (1024), light_radius (0 = unbiased), light_paths (0 = off), "
               "light_connections=0..16 (0 = off; with light_paths), "
               "low_discrepancy=0|1 (1), share=1..64 (64), adaptive=0..1000 % extra paths (50), "
               "adaptive_max=1..64 (4)";
    }

    void set_scene(const ilp_scene_desc& desc) override {
        scene_.reset();
        scene_ = std::make_unique<EmbreeScene>(desc, threads_);
        if (!sensors_.empty()) build_cache();
    }

    // The descriptors arrive checked by the SDK's adapter (ilp/plugin_descriptors.hpp); the
    // gather paths' frames also need unit normals.
    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        plugin::check_unit_normals(sensors, count);
        sensors_.assign(sensors, sensors + count);
        tiles_ = group_sensors(sensors_.data(), sensors_.size(), tile_size());
        if (scene_) build_cache();
    }

    void estimate(const ilp_estimate_args& args) override {
        const ilp_light_emission* emission = plugin::emission_of(args);
        const size_t block_sensors = args.sensor_end - args.sensor_begin;
        // The host may cancel a long call (ilp_host_callbacks): every light's paths and every
        // tile's connections first ask (the pool), which stops at the first Failure and rethrows it.
        const plugin::Host host(args);
        const std::vector<uint32_t> order = spatial_order(args.lights, args.light_count);
        std::vector<uint64_t> rays(threads_, 0);
        std::vector<std::vector<std::vector<PathVertex>>> scratch(cached_ ? 0 : threads_);
        std::vector<ShareWeights> weight_scratch(cached_ ? 0 : threads_);
        // The light-side first bounce: M paths from every light of the block.
        std::vector<std::vector<LightSample>> light_samples(light_paths_ > 0 && settings_.bounces > 0 ? args.light_count : 0);
        if (!light_samples.empty())
            pool_->run(args.light_count, [&](size_t l, unsigned) {
                // A light with an emission profile has no light-side strategy (light_connection.cpp).
                if (emission && emission[l].profile != ILP_ISOTROPIC) return;
                trace_light_paths(*scene_, args.lights + 3 * l, settings_.seed, light_paths_, light_samples[l]);
            }, host);
        // The tiles with a member in the block; each is connected whole (its members share
        // paths), and only its members inside the block are written.
        std::vector<size_t> tiles;
        for (size_t t = 0; t < tiles_.tile_count(); ++t)
            for (size_t i = 0; i < tiles_.size(t); ++i) {
                const size_t s = tiles_.of(t)[i];
                if (s >= args.sensor_begin && s < args.sensor_end) {
                    tiles.push_back(t);
                    break;
                }
            }
        std::vector<ConnectionScratch> connection_scratch(threads_);
        pool_->run(tiles.size(), [&](size_t k, unsigned worker) {
            const size_t t = tiles[k], g = tiles_.size(t);
            const uint32_t* members = tiles_.of(t);
            std::vector<uint32_t> counts(g);
            for (size_t i = 0; i < g; ++i) counts[i] = paths_[members[i]];
            std::vector<const std::vector<PathVertex>*> vertices(g);
            const ShareWeights* weights = nullptr;
            if (cached_) {
                for (size_t i = 0; i < g; ++i) vertices[i] = &cache_[members[i]];
                if (g > 1) weights = &weights_[t];
            } else {
                std::vector<std::vector<PathVertex>>& traced = scratch[worker];
                traced.resize(g);
                for (size_t i = 0; i < g; ++i) {
                    traced[i].clear();
                    trace_gather_paths(*scene_, sensors_[members[i]], members[i], sensor_settings(members[i]),
                                       traced[i]);
                    vertices[i] = &traced[i];
                }
                if (g > 1) {
                    rays[worker] += share_weights(*scene_, sensors_.data(), members, g, vertices.data(),
                                                  counts.data(), settings_.samples, weight_scratch[worker]);
                    weights = &weight_scratch[worker];
                }
            }
            ConnectionTask task;
            task.lights = args.lights;
            task.light_count = args.light_count;
            task.order = order.data();
            task.emission = emission;
            task.profiles = &profiles_;
            task.samples = settings_.samples;  // B: batches of a shared tile (path_sharing.hpp)
            task.min_distance2 = min_distance2_;
            task.light_paths = light_samples.empty() ? 0 : light_paths_;
            task.light_samples = light_samples.empty() ? nullptr : light_samples.data();
            task.light_connections = light_samples.empty() ? 0 : light_connections_;
            task.bounces = settings_.bounces;
            task.seed = settings_.seed;
            task.sensor_begin = args.sensor_begin;
            task.sensor_end = args.sensor_end;
            task.irradiance = args.irradiance;
            task.std_error = args.std_error;
            task.stride = 3 * block_sensors;
            TileInput tile;
            tile.sensors = sensors_.data();
            tile.members = members;
            tile.member_count = g;
            tile.vertices = vertices.data();
            tile.weights = weights;
            tile.paths = counts.data();
            rays[worker] += connect_tile(*scene_, tile, task, connection_scratch[worker]);
        }, host);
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
        weights_.clear();
        cached_ = false;
        allocate();
        if (settings_.bounces == 0) {
            cache_.resize(sensors_.size());
            weights_.resize(tiles_.tile_count());
            cached_ = true;
            return;
        }
        std::vector<std::vector<PathVertex>> cache(sensors_.size());
        std::atomic<size_t> bytes{0};
        std::atomic<bool> overflow{false};
        pool_->run(sensors_.size(), [&](size_t s, unsigned) {
            if (overflow.load(std::memory_order_relaxed)) return;
            trace_gather_paths(*scene_, sensors_[s], s, sensor_settings(s), cache[s]);
            cache[s].shrink_to_fit();
            size_t b = cache[s].size() * sizeof(PathVertex) + sizeof(cache[s]);
            if (bytes.fetch_add(b) + b > max_cache_bytes_) overflow = true;
        });
        std::vector<ShareWeights> weights(tiles_.tile_count());
        std::atomic<uint64_t> weight_rays{0};
        if (!overflow)
            pool_->run(tiles_.tile_count(), [&](size_t t, unsigned) {
                const size_t g = tiles_.size(t);
                if (g < 2 || overflow.load(std::memory_order_relaxed)) return;
                std::vector<const std::vector<PathVertex>*> vertices(g);
                std::vector<uint32_t> counts(g);
                for (size_t i = 0; i < g; ++i) {
                    vertices[i] = &cache[tiles_.of(t)[i]];
                    counts[i] = paths_[tiles_.of(t)[i]];
                }
                weight_rays += share_weights(*scene_, sensors_.data(), tiles_.of(t), g, vertices.data(),
                                             counts.data(), settings_.samples, weights[t]);
                size_t b = weights[t].bytes();
                if (bytes.fetch_add(b) + b > max_cache_bytes_) overflow = true;
            });
        size_t vertex_count = 0;
        for (const auto& c : cache) vertex_count += c.size();
        if (!overflow) {
            cache_ = std::move(cache);
            weights_ = std::move(weights);
            cached_ = true;
        }
        if (stats_)
            std::fprintf(stderr,
                         "pathtrace: set_sensors sensors=%zu samples=%u bounces=%u vertices=%zu "
                         "(%.2f per path) tiles=%zu (share %u) share_rays=%llu cache=%s\n",
                         sensors_.size(), settings_.samples, settings_.bounces, vertex_count,
                         sensors_.empty() ? 0.0 : double(vertex_count) / double(total_paths()),
                         tiles_.tile_count(), tile_size(), static_cast<unsigned long long>(weight_rays.load()),
                         cached_ ? "yes" : "no (over max_cache_mb, re-tracing per block)");
    }

    // Paths per sensor (path_allocation.hpp).
    void allocate() {
        AllocationSettings a = allocation_;
        if (light_paths_ > 0) a.extra = 0;
        const PathAllocation alloc = allocate_paths(*scene_, sensors_.data(), sensors_.size(), settings_, a, *pool_);
        paths_ = alloc.paths;
        if (stats_) {
            const uint64_t total = total_paths();
            uint64_t above = 0, most = 0;
            for (uint32_t n : paths_) {
                above += n > settings_.samples;
                most = std::max<uint64_t>(most, n);
            }
            std::fprintf(stderr,
                         "pathtrace: allocation extra=%.2f paths=%llu (%.3f x samples) sensors_above=%llu most=%llu "
                         "pilot_rays=%llu\n",
                         a.extra, static_cast<unsigned long long>(total),
                         paths_.empty() ? 0.0 : double(total) / double(paths_.size()) / settings_.samples,
                         static_cast<unsigned long long>(above), static_cast<unsigned long long>(most),
                         static_cast<unsigned long long>(alloc.rays));
        }
    }

    uint64_t total_paths() const {
        uint64_t total = 0;
        for (uint32_t n : paths_) total += n;
        return total;
    }

    GatherSettings sensor_settings(size_t s) const {
        GatherSettings g = settings_;
        g.samples = paths_[s];
        return g;
    }

    // Sensors per path-sharing tile: `share`, but 1 where sharing does not apply (no bounces, or
    // the light-side first bounce, whose balance heuristic is per sensor), and fewer where the
    // tile's G x N paths would pass kMaxSharedPaths (sharing matters at low N).
    uint32_t tile_size() const {
        if (settings_.bounces == 0 || light_paths_ > 0) return 1;
        return std::max<uint32_t>(1, std::min<uint32_t>(share_, kMaxSharedPaths / settings_.samples));
    }

    static constexpr uint32_t kDefaultShare = 64;
    static constexpr long long kDefaultAdaptive = 50;
    static constexpr uint32_t kMaxSharedPaths = 8192;

    GatherSettings settings_;
    plugin::EmissionProfiles profiles_;
    unsigned threads_ = 1;
    size_t max_cache_bytes_ = 0;
    float min_distance2_ = 0.0f;
    uint32_t light_paths_ = 0;
    uint32_t light_connections_ = 0;
    bool stats_ = false;
    std::unique_ptr<plugin::ThreadPool> pool_;
    std::unique_ptr<EmbreeScene> scene_;
    std::vector<ilp_sensor_desc> sensors_;
    std::vector<std::vector<PathVertex>> cache_;
    SensorTiles tiles_;
    uint32_t share_ = 1;
    std::vector<ShareWeights> weights_;  // per tile, share_weights() (empty for one member)
    AllocationSettings allocation_;
    std::vector<uint32_t> paths_;        // gather paths per sensor (path_allocation.hpp)
    bool cached_ = false;
};

}  // namespace ilp::pathtrace

ILP_EXPORT_ESTIMATOR(ilp::pathtrace::PathtraceEstimator, "pathtrace", "1.0.0",
                     "Monte Carlo global illumination (Lambertian, up to 8 bounces) via Embree 3",
                     ILP_CAP_GLOBAL_ILLUMINATION | ILP_CAP_STOCHASTIC | ILP_CAP_COLOURED |
                         ILP_CAP_EMISSION_PROFILES)
