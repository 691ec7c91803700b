// Goal regions -> measurement points (paper §3.2: the goal is sampled on the surfaces).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "random/random.hpp"
#include "geometry/ray_scene.hpp"
#include "geometry/surface_sampling.hpp"
#include "geometry/measured_side.hpp"
#include "goal/region_overlap.hpp"
#include "ilp/error.hpp"
#include "goal/region_label.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

namespace {


// Regions without an explicit count share goal.sensor_count by area (largest remainder, so
// the shares add up exactly), each getting at least one.
std::vector<size_t> sensor_counts(const Goal& goal, const std::vector<double>& areas) {
    std::vector<size_t> counts(areas.size(), 0);
    double shared_area = 0;
    for (size_t r = 0; r < areas.size(); ++r) {
        if (goal.regions[r].sensors > 0) counts[r] = size_t(goal.regions[r].sensors);
        else shared_area += areas[r];
    }
    if (shared_area <= 0) return counts;
    size_t total = size_t(std::max(1, goal.sensor_count)), given = 0;
    std::vector<std::pair<double, size_t>> remainders;
    for (size_t r = 0; r < areas.size(); ++r) {
        if (goal.regions[r].sensors > 0) continue;
        double exact = double(total) * areas[r] / shared_area;
        counts[r] = size_t(std::floor(exact));
        given += counts[r];
        remainders.push_back({exact - std::floor(exact), r});
    }
    std::stable_sort(remainders.begin(), remainders.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (size_t i = 0; given < total && i < remainders.size(); ++i, ++given) ++counts[remainders[i].second];
    for (size_t r = 0; r < areas.size(); ++r)
        if (goal.regions[r].sensors <= 0 && counts[r] == 0) counts[r] = 1;
    return counts;
}

}  // namespace

std::vector<Sensor> sample_sensors(const Scene& scene, const Goal& goal) {
    return sample_sensors(scene, goal, SensorFilter(), nullptr);
}

std::vector<Sensor> sample_sensors(const Scene& scene, const Goal& goal, const SensorFilter& keep,
                                   SensorSamplingReport* report) {
    const bool painted = goal.kind == GoalKind::Painted;
    if (painted && !scene.has_vertex_colors())
        throw Error(goal.source, 0,
                    "a painted goal needs a scene with vertex colours, and " + scene.source() +
                        " has none (export the mesh with per-vertex colours, e.g. PLY or OBJ 'v x y z r g b')");
    if (goal.regions.empty()) throw Error(goal.source, 0, "the goal has no regions");
    if (goal.sensor_count < 1 || goal.sensor_count > Goal::kMaxSensors)
        throw Error(goal.source, 0, "sensors: " + std::to_string(goal.sensor_count) + " is not in 1 .. " +
                                        std::to_string(Goal::kMaxSensors));
    if (!(goal.offset >= 0) || !std::isfinite(goal.offset)) throw Error(goal.source, 0, "offset must be finite and >= 0");

    const auto& colors = scene.vertex_colors();
    auto unpainted = [&](uint32_t t) {
        if (!painted || !goal.unpainted) return false;
        const Rgb u = *goal.unpainted;
        for (uint32_t v : scene.triangles()[t].v)
            if (colors[v] == u) return true;
        return false;
    };

    // Select, then count: every region must be known to select something before any sampling.
    std::vector<geometry::AreaTable> tables;
    std::vector<double> areas;
    for (size_t r = 0; r < goal.regions.size(); ++r) {
        std::vector<uint32_t> tris;
        try {
            tris = goal.regions[r].select.select(scene, ilp::goal::region_label(goal, r));
        } catch (const Error& e) {
            throw Error(goal.source, 0, e.what());
        }
        size_t selected = tris.size();
        if (painted && goal.unpainted)
            tris.erase(std::remove_if(tris.begin(), tris.end(), unpainted), tris.end());
        tables.push_back(geometry::area_table(scene, tris));
        areas.push_back(tables.back().total());
        if (tables.back().triangles.empty()) {
            std::string why = selected == 0 ? "selects no triangles of " + scene.source() +
                                                  " (check its material / group / box / facing)"
                              : tris.empty() ? "selects only unpainted triangles"
                                             : "selects only zero-area triangles";
            throw Error(goal.source, 0, ilp::goal::region_label(goal, r) + " " + why);
        }
    }
    {
        std::vector<std::vector<uint32_t>> selections;
        for (const auto& t : tables) selections.push_back(t.triangles);
        ilp::goal::warn_conflicting_regions(goal, selections, scene.triangle_count());
    }
    std::vector<size_t> counts = sensor_counts(goal, areas);

    std::unique_ptr<geometry::RayScene> rays;  // built only when some region needs the side test
    auto get_rays = [&]() -> const geometry::RayScene& {
        if (!rays) rays = std::make_unique<geometry::RayScene>(scene);
        return *rays;
    };

    ilp::geometry::SideCache side_cache;
    std::vector<Sensor> sensors;
    size_t total = 0;
    for (size_t c : counts) total += c;
    sensors.reserve(total);
    if (report) report->regions.assign(goal.regions.size(), RegionSampling{});
    for (size_t r = 0; r < goal.regions.size(); ++r) {
        const GoalRegion& region = goal.regions[r];
        ilp::geometry::SideResolver sides(scene, region.select, &side_cache);
        // Draws n points from one stream into sensors; returns how many the filter dropped.
        auto draw = [&](size_t n, uint64_t stream, size_t wanted) {
            random::Random rng(random::stream_seed(goal.seed, stream));
            std::vector<geometry::SurfaceSample> samples = geometry::sample_area(scene, tables[r], n, rng);
            if (sides.needs_rays()) {
                std::vector<uint32_t> used;
                used.reserve(samples.size());
                for (const auto& s : samples) used.push_back(s.triangle);
                sides.prepare(used, get_rays);
            }
            size_t dropped = 0, kept = 0;
            for (const auto& s : samples) {
                if (kept == wanted) break;
                Sensor sensor;
                sensor.normal = sides.normal(s.triangle);
                sensor.position = s.position + sensor.normal * goal.offset;
                sensor.weight = region.weight;
                sensor.region = uint32_t(r);
                sensor.triangle = s.triangle;
                if (painted) {
                    const Triangle& t = scene.triangles()[s.triangle];
                    const Rgb &c0 = colors[t.v[0]], &c1 = colors[t.v[1]], &c2 = colors[t.v[2]];
                    for (int k = 0; k < 3; ++k)
                        sensor.target[k] = (c0[k] * s.b0 + c1[k] * s.b1 + c2[k] * s.b2) * goal.paint_scale;
                } else if (goal.kind == GoalKind::Regions || goal.kind == GoalKind::Requirements) {
                    sensor.target = region.target;
                }
                if (keep && !keep(sensor)) {
                    ++dropped;
                    continue;
                }
                sensors.push_back(sensor);
                ++kept;
            }
            return std::pair<size_t, size_t>(kept + dropped, dropped);
        };
        // One stream per region: adding or editing a region leaves the others' sensors alone.
        // The first draw is the sampling without a filter; dropped points are replaced by
        // further draws from the region's own later streams, sized by the share kept so far.
        auto [drawn, dropped] = draw(counts[r], r, counts[r]);
        size_t missing = dropped;
        for (uint64_t attempt = 1; keep && missing > 0 && attempt <= 12; ++attempt) {
            const double kept_share = double(drawn - dropped) / double(drawn);
            if (kept_share == 0 && drawn >= 4 * counts[r]) break;  // the whole region faces no admissible air
            const size_t n = kept_share > 0 ? size_t(std::ceil(double(missing) / kept_share * 1.2)) + 2
                                            : std::max<size_t>(counts[r], 16);
            auto [d2, x2] = draw(std::min<size_t>(n, 64 * counts[r] + 64), uint64_t(r) | (attempt << 40), missing);
            drawn += d2;
            dropped += x2;
            missing -= d2 - x2;
        }
        if (report) {
            report->regions[r].drawn = drawn;
            report->regions[r].unreachable = dropped;
            report->regions[r].sensors = counts[r] - missing;
        }
    }
    return sensors;
}

}  // namespace ilp
