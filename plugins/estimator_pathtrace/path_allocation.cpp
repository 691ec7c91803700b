#include "path_allocation.hpp"

#include <algorithm>
#include <cmath>

#include "ilp/splitmix64.hpp"
#include "light_connection.hpp"
#include "path_sharing.hpp"

namespace ilp::pathtrace {
namespace {

// How far along from a sensor to its pilot vertex a proxy light sits.
constexpr float kProxyFraction = 0.85f;

// The proxy lights: for proxy j, sensor j * count / K and the first vertex of one of its pilot
// paths (cycling through them), 85 % of the way there. Fewer where sensors have no vertex.
std::vector<float> proxy_lights(const ilp_sensor_desc* sensors, size_t count,
                                const std::vector<std::vector<PathVertex>>& pilot, uint32_t wanted) {
    std::vector<float> lights;
    const size_t k = std::min<size_t>(wanted, count);
    for (size_t j = 0; j < k; ++j) {
        const size_t s = j * count / k;
        const std::vector<PathVertex>& list = pilot[s];
        std::vector<size_t> first;
        for (size_t v = 0; v < list.size(); ++v)
            if (v == 0 || list[v - 1].path != list[v].path) first.push_back(v);
        if (first.empty()) continue;
        const PathVertex& y = list[first[j % first.size()]];
        for (int c = 0; c < 3; ++c)
            lights.push_back(sensors[s].position[c] + kProxyFraction * (y.position[c] - sensors[s].position[c]));
    }
    return lights;
}

}  // namespace

std::vector<uint32_t> paths_for_scores(const std::vector<float>& score, uint32_t samples, uint32_t max_factor,
                                       double budget) {
    const double n = samples, f = std::max<uint32_t>(1, max_factor);
    auto count_at = [&](double t, size_t s) {
        const double c = score[s];
        if (!(c > t)) return n;
        return std::min(f * n, std::floor(n * (c / t) * (c / t)));
    };
    auto total_at = [&](double t) {
        double sum = 0;
        for (size_t s = 0; s < score.size(); ++s) sum += count_at(t, s);
        return sum;
    };
    double hi = 0;
    for (float c : score) hi = std::max(hi, double(c));
    std::vector<uint32_t> paths(score.size(), samples);
    if (!(hi > 0) || !(budget > total_at(hi))) return paths;
    // total_at falls with t; the smallest t (most paths) within the budget, by bisection on log t
    // (a fixed number of steps: a function of the scores alone).
    // First bracket: down to where the highest score gets F N paths; where the budget reaches
    // past that, down to where every sensor with a score does.
    double lo = hi / std::sqrt(f) * 0.5;
    if (total_at(lo) <= budget) {
        double least = hi;
        for (float c : score)
            if (c > 0) least = std::min(least, double(c));
        hi = lo;
        lo = least / std::sqrt(f) * 0.5;
    }
    if (total_at(lo) <= budget) {
        hi = lo;
    } else {
        for (int it = 0; it < 100; ++it) {
            const double mid = std::sqrt(lo * hi);
            if (total_at(mid) <= budget) hi = mid; else lo = mid;
        }
    }
    for (size_t s = 0; s < score.size(); ++s) paths[s] = static_cast<uint32_t>(count_at(hi, s));
    return paths;
}

PathAllocation allocate_paths(const EmbreeScene& scene, const ilp_sensor_desc* sensors, size_t count,
                              const GatherSettings& gather, const AllocationSettings& settings,
                              plugin::ThreadPool& pool) {
    PathAllocation out;
    out.paths.assign(count, gather.samples);
    out.score.assign(count, 0.0f);
    if (!(settings.extra > 0) || gather.bounces == 0 || count == 0 || settings.max_factor <= 1) return out;
    // The pilot's own stream: never the estimate's paths.
    GatherSettings pilot_settings = gather;
    pilot_settings.seed = splitmix64(gather.seed ^ 0x70696C6F74ull);
    pilot_settings.samples = std::max<uint32_t>(2, std::min(gather.samples, settings.pilot_paths));
    std::vector<std::vector<PathVertex>> pilot(count);
    pool.run(count, [&](size_t s, unsigned) { trace_gather_paths(scene, sensors[s], s, pilot_settings, pilot[s]); });
    const std::vector<float> lights = proxy_lights(sensors, count, pilot, settings.proxy_lights);
    const size_t k = lights.size() / 3;
    if (k == 0) return out;
    std::vector<uint32_t> order(k);
    for (size_t l = 0; l < k; ++l) order[l] = static_cast<uint32_t>(l);
    std::vector<ConnectionScratch> scratch(pool.size());
    std::vector<uint64_t> rays(count, 0);
    pool.run(count, [&](size_t s, unsigned worker) {
        std::vector<float> value(3 * k), error(3 * k);
        ConnectionTask task;
        task.lights = lights.data();
        task.light_count = k;
        task.order = order.data();
        task.samples = pilot_settings.samples;
        task.sensor_begin = s;
        task.sensor_end = s + 1;
        task.irradiance = value.data();
        task.std_error = error.data();
        task.stride = 3;
        const uint32_t member = static_cast<uint32_t>(s);
        const std::vector<PathVertex>* vertices = &pilot[s];
        TileInput tile;
        tile.sensors = sensors;
        tile.members = &member;
        tile.member_count = 1;
        tile.vertices = &vertices;
        rays[s] = connect_tile(scene, tile, task, scratch[worker]);
        // Per proxy light, not per proxy design: scoring designs of 8 proxy lights (the root sum
        // of squared errors over the summed value) measured worse on the demo flat (p95 7.4 %
        // against 6.6 % at +50 %).
        double sum = 0;
        size_t reached = 0;
        for (size_t l = 0; l < k; ++l) {
            const double e = (value[3 * l] + value[3 * l + 1] + value[3 * l + 2]) / 3.0;
            const double u = (error[3 * l] + error[3 * l + 1] + error[3 * l + 2]) / 3.0;
            if (!(e > 0)) continue;
            sum += std::min(1.0, u / e);
            ++reached;
        }
        out.score[s] = reached ? static_cast<float>(sum / double(reached)) : 0.0f;
    });
    for (uint64_t r : rays) out.rays += r;
    const double budget = (1.0 + settings.extra) * double(gather.samples) * double(count);
    out.paths = paths_for_scores(out.score, gather.samples, settings.max_factor, budget);
    return out;
}

}  // namespace ilp::pathtrace
