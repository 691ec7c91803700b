// Adaptive allocation of gather paths: more paths for the sensors whose estimate is noisiest
// relative to its value, within a total budget. Decided once per sensor set, before any light is
// known, so that an entry still depends on its own light alone (not on the block it came in).
//
// A pilot, independent of the estimate's paths (its own seed stream, never used for any entry),
// traces P unshared gather paths per sensor and connects them to K proxy lights: points 85 % of
// the way from a sensor to the first vertex of one of its pilot paths, i.e. in free space just
// off the surfaces the sensors see, spread over the sensor set. A sensor's score c_s is the mean
// over the proxy lights that reach it of its entry's relative standard error (capped at 1): high
// where a typical light arrives mostly through the noisy indirect term (corners, rooms that see
// few lights) or hits a nearby surface hard. With error ~ 1/sqrt(n), equalising c_s sqrt(N/n_s)
// asks n_s = N (c_s / t)^2, clamped to [N, F N]; t is the smallest threshold whose total
// sum_s n_s stays within (1 + extra) N x sensors.
//
// Unbiased: n_s is a function of the pilot, which is independent of the paths it allocates, so
// every entry is the same unbiased estimator as with fixed counts (the shared tiles' balance
// heuristic takes the members' unequal counts, path_sharing.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "embree_scene.hpp"
#include "gather_paths.hpp"
#include "ilp/plugin_thread_pool.hpp"

namespace ilp::pathtrace {

struct AllocationSettings {
    double extra = 0.5;           // extra paths, as a fraction of samples x sensors (0 = off)
    uint32_t max_factor = 4;      // at most this many times `samples` for one sensor
    uint32_t pilot_paths = 32;    // P (at most `samples`)
    uint32_t proxy_lights = 64;   // K (at most the sensor count)
};

struct PathAllocation {
    std::vector<uint32_t> paths;  // n_s per sensor
    std::vector<float> score;     // c_s per sensor (for the statistics)
    uint64_t rays = 0;            // the pilot's shadow rays
};

// Paths per sensor: `gather.samples` each when `settings.extra` is 0 or there are no bounces.
PathAllocation allocate_paths(const EmbreeScene& scene, const ilp_sensor_desc* sensors, size_t count,
                              const GatherSettings& gather, const AllocationSettings& settings,
                              plugin::ThreadPool& pool);

// The per-sensor counts n_s = N (c_s / t)^2 clamped to [N, F N] with the smallest t whose total
// stays within `budget` paths.
std::vector<uint32_t> paths_for_scores(const std::vector<float>& score, uint32_t samples, uint32_t max_factor,
                                       double budget);

}  // namespace ilp::pathtrace
