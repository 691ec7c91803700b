// estimator_pathtrace against analytic answers: bounces=0 is estimator_direct; a closed sphere
// (the "furnace") has a closed-form indirect term wherever the light is; the error of a room
// lit only through a door falls like 1/sqrt(N); and results are pure functions of the seed.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/scene.hpp"

namespace {

using ilp::Vec3;

struct Mesh {
    std::vector<Vec3> p;
    std::vector<ilp::Triangle> t;
    std::vector<ilp::Material> m;

    uint32_t material(ilp::Rgb albedo) {
        m.push_back({"m" + std::to_string(m.size()), albedo});
        return static_cast<uint32_t>(m.size() - 1);
    }
    void quad(Vec3 a, Vec3 b, Vec3 c, Vec3 d, uint32_t mat) {
        const uint32_t k = static_cast<uint32_t>(p.size());
        p.insert(p.end(), {a, b, c, d});
        t.push_back({{k, k + 1, k + 2}, mat, 0});
        t.push_back({{k, k + 2, k + 3}, mat, 0});
    }
    // Axis-aligned box, all six faces (their winding is deliberately not consistent).
    void box(Vec3 lo, Vec3 hi, uint32_t mat) {
        quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}, mat);
        quad({lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}, mat);
        quad({lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {lo.x, lo.y, hi.z}, mat);
        quad({hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z}, {hi.x, lo.y, lo.z}, mat);
        quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z}, mat);
        quad({lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}, mat);
    }
    ilp::Scene scene() const { return ilp::Scene::from_triangles(p, t, m, {}); }
};

// A 6 x 3 x 4 room with a box occluder and coloured walls.
ilp::Scene room_with_box() {
    Mesh mesh;
    uint32_t walls = mesh.material({0.7f, 0.6f, 0.5f});
    uint32_t block = mesh.material({0.2f, 0.5f, 0.8f});
    mesh.box({0, 0, 0}, {6, 3, 4}, walls);
    mesh.box({2, 0, 1.5f}, {3.5f, 1.5f, 2.5f}, block);
    return mesh.scene();
}

std::vector<ilp::SensorPoint> room_sensors() {
    std::vector<ilp::SensorPoint> s;
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 15; ++j)
            s.push_back({{0.1f + 5.8f * i / 19.0f, 1e-3f, 0.1f + 3.8f * j / 14.0f}, {0, 1, 0}});
    for (int i = 0; i < 10; ++i)  // and a wall, to get grazing and back-facing lights
        s.push_back({{5.999f, 0.2f + 0.25f * i, 0.3f + 0.3f * i}, {-1, 0, 0}});
    return s;
}

std::vector<Vec3> room_lights() {
    std::vector<Vec3> l;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) l.push_back({0.4f + i, 2.0f + 0.15f * ((i + j) % 5), 0.3f + 0.68f * j});
    return l;
}

// Icosphere of radius r (20 * 4^level triangles) centred at the origin. inward: winding gives
// inward normals; the estimator must not care either way.
Mesh icosphere(int level, float r, ilp::Rgb albedo, bool inward) {
    const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Vec3> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                           {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    std::vector<std::array<uint32_t, 3>> f = {
        {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (auto& x : v) x = ilp::normalize(x);
    for (int l = 0; l < level; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(ilp::normalize((v[a] + v[b]) * 0.5f));
            return mid[key] = static_cast<uint32_t>(v.size() - 1);
        };
        std::vector<std::array<uint32_t, 3>> next;
        for (auto& t : f) {
            uint32_t a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
            next.push_back({t[0], a, c});
            next.push_back({t[1], b, a});
            next.push_back({t[2], c, b});
            next.push_back({a, b, c});
        }
        f = std::move(next);
    }
    Mesh mesh;
    uint32_t mat = mesh.material(albedo);
    for (auto& x : v) mesh.p.push_back(x * r);
    for (auto& t : f) {  // the base faces wind outwards
        if (inward)
            mesh.t.push_back({{t[0], t[2], t[1]}, mat, 0});
        else
            mesh.t.push_back({{t[0], t[1], t[2]}, mat, 0});
    }
    return mesh;
}

// Every stride-th facet of a sphere's mesh: a sensor at its centre, 1 mm inside, facing the
// centre; and the mesh's total area (the furnace's analytic term divides by it).
std::vector<ilp::SensorPoint> facet_sensors(const ilp::Scene& scene, size_t stride) {
    std::vector<ilp::SensorPoint> sensors;
    for (size_t t = 0; t < scene.triangle_count(); t += stride) {
        const auto& v = scene.triangles()[t].v;
        Vec3 ctr = (scene.positions()[v[0]] + scene.positions()[v[1]] + scene.positions()[v[2]]) / 3.0f;
        Vec3 n = scene.triangle_normal(t);
        if (ilp::dot(n, ctr) > 0) n = -n;
        sensors.push_back({ctr + n * 1e-3f, n});
    }
    return sensors;
}

double total_area(const ilp::Scene& scene) {
    double area = 0;
    for (size_t t = 0; t < scene.triangle_count(); ++t) area += scene.triangle_area(t);
    return area;
}

struct TraceResult {
    std::vector<float> value, error;
};

TraceResult run(ilp::RadianceEstimator& est, const std::vector<Vec3>& lights, size_t sensor_count) {
    TraceResult r;
    r.value.assign(lights.size() * sensor_count * 3, -1.0f);
    r.error.assign(r.value.size(), -1.0f);
    est.estimate(lights.data(), lights.size(), 0, sensor_count, r.value.data(), r.error.data());
    return r;
}

std::unique_ptr<ilp::RadianceEstimator> make(const ilp::PluginRegistry& reg, const std::string& name,
                                             const ilp::EstimatorOptions& options,
                                             const ilp::Scene& scene,
                                             const std::vector<ilp::SensorPoint>& sensors) {
    auto est = reg.create(name, options);
    est->set_scene(scene);
    est->set_sensors(sensors);
    return est;
}

// Largest relative difference, entries below `floor` compared absolutely against it.
double max_relative_difference(const std::vector<float>& a, const std::vector<float>& b,
                               double floor) {
    REQUIRE(a.size() == b.size());
    double worst = 0;
    for (size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, std::fabs(double(a[i]) - b[i]) / std::max(floor, std::fabs(double(b[i]))));
    return worst;
}

void check_equals_direct(const ilp::PluginRegistry& reg, const ilp::Scene& scene,
                         const std::vector<ilp::SensorPoint>& sensors,
                         const std::vector<Vec3>& lights) {
    auto direct = make(reg, "direct", {}, scene, sensors);
    auto pt = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
    TraceResult d = run(*direct, lights, sensors.size()), p = run(*pt, lights, sensors.size());
    double peak = *std::max_element(d.value.begin(), d.value.end());
    REQUIRE(peak > 0);
    size_t lit = std::count_if(d.value.begin(), d.value.end(), [](float x) { return x > 0; });
    size_t shadowed = std::count(d.value.begin(), d.value.end(), 0.0f);
    MESSAGE(sensors.size() << " sensors x " << lights.size() << " lights: " << lit / 3
                           << " lit entries, " << shadowed / 3 << " exactly zero");
    CHECK(shadowed > 0);  // the scene must exercise occlusion, or the comparison proves little
    CHECK(max_relative_difference(p.value, d.value, 1e-12 * peak) <= 1e-5);
    CHECK(*std::max_element(p.error.begin(), p.error.end()) == 0.0f);  // no Monte Carlo term
}

}  // namespace

TEST_CASE("pathtrace: is listed with GI, stochastic and coloured capabilities") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("pathtrace");
    const uint64_t caps = est->info().capabilities;
    CHECK((caps & ILP_CAP_GLOBAL_ILLUMINATION) != 0);
    CHECK((caps & ILP_CAP_STOCHASTIC) != 0);
    CHECK((caps & ILP_CAP_COLOURED) != 0);
    CHECK_THROWS_AS(reg.create("pathtrace", {{"bounce", "2"}}), ilp::Error);
    CHECK_THROWS_AS(reg.create("pathtrace", {{"bounces", "9"}}), ilp::Error);
    CHECK_THROWS_AS(reg.create("pathtrace", {{"samples", "0"}}), ilp::Error);
    CHECK_THROWS_AS(reg.create("pathtrace", {{"light_radius", "-1"}}), ilp::Error);
    // estimate before set_scene is a reported error, not a crash
    float out[3];
    Vec3 light{0, 1, 0};
    CHECK_THROWS_AS(est->estimate(&light, 1, 0, 0, out, nullptr), ilp::Error);
}

TEST_CASE("pathtrace: bounces=0 equals estimator_direct in a room with an occluder") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    check_equals_direct(reg, room_with_box(), room_sensors(), room_lights());
}

TEST_CASE("pathtrace: bounces=0 equals estimator_direct on the demo apartment") {
    const std::string path = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
    if (!std::ifstream(path)) {
        MESSAGE("skipped: " << path << " is absent");
        return;
    }
    ilp::Scene scene = ilp::Scene::load(path);
    const ilp::Bounds& b = scene.bounds();
    const Vec3 up = scene.up();
    // Sensors on up-facing triangles near the bottom of the scene (the floors), one per triangle
    // centroid, lifted 1 mm.
    std::vector<ilp::SensorPoint> sensors;
    for (size_t t = 0; t < scene.triangle_count() && sensors.size() < 400; ++t) {
        Vec3 n = scene.triangle_normal(t);
        const auto& v = scene.triangles()[t].v;
        Vec3 c = (scene.positions()[v[0]] + scene.positions()[v[1]] + scene.positions()[v[2]]) / 3.0f;
        if (std::fabs(ilp::dot(n, up)) > 0.99f && ilp::dot(c - b.lo, up) < 0.2f)
            sensors.push_back({c + up * 1e-3f, up});
    }
    REQUIRE(sensors.size() > 10);
    std::vector<Vec3> lights;
    const Vec3 e = b.extent();
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            Vec3 p = b.lo + Vec3{e.x * (i + 0.5f) / 8, e.y * (i + 0.5f) / 8, e.z * (j + 0.5f) / 8};
            // keep the height at 2.2 scene units above the floor along `up`
            p = p + up * (2.2f - ilp::dot(p - b.lo, up));
            lights.push_back(p);
        }
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    check_equals_direct(reg, scene, sensors, lights);
}

// A closed sphere of radius R and albedo rho, light of flux 1 anywhere inside: every wall point
// receives all flux once by the first bounce, and in a sphere the form factor between two wall
// elements is dA / (4 pi R^2) whatever their positions, so the indirect irradiance is uniform,
// E_ind = (1 / A) (rho + rho^2 + ... + rho^B), even though the direct term is not.
TEST_CASE("pathtrace: furnace, a closed sphere, matches the analytic indirect term") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Rgb albedo{0.5f, 0.3f, 0.8f};
    const float radius = 2.0f;
    struct Case {
        int bounces;
        bool inward;
        Vec3 light;
    };
    for (Case c : {Case{2, true, {0.6f, -0.4f, 0.2f}}, Case{2, false, {0, 0, 0}},
                   Case{8, false, {-0.5f, 0.3f, 0.7f}}}) {
        CAPTURE(c.bounces);
        CAPTURE(c.inward);
        Mesh mesh = icosphere(5, radius, albedo, c.inward);
        ilp::Scene scene = mesh.scene();
        const double area = total_area(scene);
        // Sensors at facet centres, 1 mm inside, facing the centre.
        const std::vector<ilp::SensorPoint> sensors = facet_sensors(scene, 97);
        const std::vector<Vec3> lights = {c.light};
        auto direct = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
        // The plain estimator (each sensor its own independent paths), whose standard error the
        // coverage below tests; and the default (scrambled Sobol first bounce, paths shared among
        // 32 neighbours at 256 paths), which must keep the analytic mean and come closer to it
        // per sensor.
        auto gi = make(reg, "pathtrace",
                       {{"bounces", std::to_string(c.bounces)}, {"samples", "256"}, {"seed", "7"},
                        {"share", "1"}, {"low_discrepancy", "0"}},
                       scene, sensors);
        auto gi_default = make(reg, "pathtrace",
                               {{"bounces", std::to_string(c.bounces)}, {"samples", "256"}, {"seed", "7"}},
                               scene, sensors);
        // Sharing alone (every sensor 256 paths, adaptive=0), shared and unshared: a sensor's
        // weights for a path sum to 1 over the tile, so sharing moves light between sensors and
        // the total stays the same. (With adaptive allocation the members' counts differ and the
        // weights sum to that only on average.)
        auto gi_equal = make(reg, "pathtrace",
                             {{"bounces", std::to_string(c.bounces)}, {"samples", "256"}, {"seed", "7"}, {"adaptive", "0"}},
                             scene, sensors);
        auto gi_unshared = make(reg, "pathtrace",
                                {{"bounces", std::to_string(c.bounces)}, {"samples", "256"}, {"seed", "7"}, {"share", "1"},
                                 {"adaptive", "0"}},
                                scene, sensors);
        TraceResult d = run(*direct, lights, sensors.size()), g = run(*gi, lights, sensors.size()),
               gd = run(*gi_default, lights, sensors.size()), gu = run(*gi_unshared, lights, sensors.size()),
               ge = run(*gi_equal, lights, sensors.size());
        for (int ch = 0; ch < 3; ++ch) {
            CAPTURE(ch);
            double series = 0, rk = 1;
            for (int k = 1; k <= c.bounces; ++k) series += (rk *= albedo[ch]);
            const double expected = series / area;
            double sum = 0, var = 0, sum_default = 0, sum_unshared = 0, sum_equal = 0, dev = 0, dev_default = 0;
            size_t covered = 0;
            for (size_t s = 0; s < sensors.size(); ++s) {
                const double ind = double(g.value[3 * s + ch]) - d.value[3 * s + ch];
                const double ind_default = double(gd.value[3 * s + ch]) - d.value[3 * s + ch];
                const double se = g.error[3 * s + ch];
                sum += ind;
                sum_default += ind_default;
                sum_unshared += double(gu.value[3 * s + ch]) - d.value[3 * s + ch];
                sum_equal += double(ge.value[3 * s + ch]) - d.value[3 * s + ch];
                dev += (ind - expected) * (ind - expected);
                dev_default += (ind_default - expected) * (ind_default - expected);
                var += se * se;
                covered += std::fabs(ind - expected) <= 3.0 * se;
            }
            const double n = double(sensors.size());
            const double mean = sum / n, mean_se = std::sqrt(var) / n;
            MESSAGE("bounces=" << c.bounces << " ch " << ch << ": indirect mean " << mean
                               << " expected " << expected << " (rel err "
                               << (mean - expected) / expected << ", se " << mean_se / expected
                               << "), per-sensor 3-sigma coverage " << covered << "/" << sensors.size());
            CHECK(std::fabs(mean - expected) <= 0.01 * expected);
            CHECK(std::fabs(mean - expected) <= 3.0 * mean_se + 1e-3 * expected);
            // With the light at the centre every vertex sees nearly the same direct term: the
            // reported spread is then only the facets', smaller than the facets' bias.
            if (ilp::length(c.light) > 0) CHECK(covered >= 0.95 * n);
            const double mean_default = sum_default / n;
            MESSAGE("  default: indirect mean " << mean_default << " (rel err " << (mean_default - expected) / expected
                                                << "), rms deviation " << std::sqrt(dev_default / n) / expected
                                                << " against the plain estimator's " << std::sqrt(dev / n) / expected);
            CHECK(std::fabs(mean_default - expected) <= 0.01 * expected);
            CHECK(std::fabs(sum_equal - sum_unshared) <= 1e-5 * std::fabs(sum_unshared));
            // Off-centre lights: measured 0.002-0.03x the plain estimator's squared deviation.
            // With the light at the centre every path carries nearly the same value, so the plain
            // estimator is almost exact (7e-5) while a sensor's weights, which sum to 1 over the
            // tile's sensors but not over its own, add a little (measured 2.9e-4 relative).
            if (ilp::length(c.light) > 0)
                CHECK(dev_default < 0.5 * dev);
            else
                CHECK(std::sqrt(dev_default / n) < 1e-3 * expected);
        }
    }
}

TEST_CASE("pathtrace: light_paths (light-side first bounce, MIS) and the shared default paths keep the furnace's analytic term, less noisy") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Rgb albedo{0.5f, 0.3f, 0.8f};
    const float radius = 2.0f;
    Mesh mesh = icosphere(5, radius, albedo, true);
    ilp::Scene scene = mesh.scene();
    const double area = total_area(scene);
    const std::vector<ilp::SensorPoint> sensors = facet_sensors(scene, 97);
    // A light 5 cm from the wall: its bright spot is what the light-side bounce is for.
    const std::vector<Vec3> lights = {{0.0f, radius - 0.05f, 0.0f}};
    auto direct = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
    // Both with the plain gather paths (light_paths turns sharing and adaptive allocation off;
    // share=1 adaptive=0 here makes them the same paths).
    auto plain = make(reg, "pathtrace",
                      {{"bounces", "2"}, {"samples", "1024"}, {"seed", "7"}, {"share", "1"}, {"low_discrepancy", "0"},
                       {"adaptive", "0"}},
                      scene, sensors);
    auto mis = make(reg, "pathtrace",
                    {{"bounces", "2"}, {"samples", "1024"}, {"seed", "7"}, {"light_paths", "16384"}, {"low_discrepancy", "0"}},
                    scene, sensors);
    // And the default gather paths (scrambled Sobol first bounce, paths shared among neighbours):
    // the same hot spot, found by the neighbours' paths instead of the light's.
    auto shared = make(reg, "pathtrace", {{"bounces", "2"}, {"samples", "1024"}, {"seed", "7"}}, scene, sensors);
    TraceResult d = run(*direct, lights, sensors.size()), p = run(*plain, lights, sensors.size()),
           m = run(*mis, lights, sensors.size()), sh = run(*shared, lights, sensors.size());
    for (int ch = 0; ch < 3; ++ch) {
        CAPTURE(ch);
        const double expected = (albedo[ch] + albedo[ch] * albedo[ch]) / area;
        double sum = 0, spread_plain = 0, spread_mis = 0, sum_shared = 0, spread_shared = 0;
        for (size_t s = 0; s < sensors.size(); ++s) {
            const double ind_shared = double(sh.value[3 * s + ch]) - d.value[3 * s + ch];
            sum_shared += ind_shared;
            spread_shared += (ind_shared - expected) * (ind_shared - expected);
            const double ind = double(m.value[3 * s + ch]) - d.value[3 * s + ch];
            const double ind_plain = double(p.value[3 * s + ch]) - d.value[3 * s + ch];
            sum += ind;
            spread_mis += (ind - expected) * (ind - expected);
            spread_plain += (ind_plain - expected) * (ind_plain - expected);
        }
        const double mean = sum / double(sensors.size());
        MESSAGE("ch " << ch << ": indirect mean " << mean << " expected " << expected << ", rms deviation "
                      << std::sqrt(spread_mis / double(sensors.size())) / expected << " with light paths, "
                      << std::sqrt(spread_plain / double(sensors.size())) / expected << " without");
        // Unbiased: within 2 % (the per-sensor spread over ~200 sensors leaves ~1.4 % of noise).
        CHECK(std::fabs(mean - expected) <= 0.02 * expected);
        // Same gather paths: the light-side bounce at least halves the variance (measured 0.09-0.39x).
        CHECK(spread_mis < 0.5 * spread_plain);
        const double mean_shared = sum_shared / double(sensors.size());
        MESSAGE("  default: indirect mean " << mean_shared << ", rms deviation "
                                            << std::sqrt(spread_shared / double(sensors.size())) / expected);
        CHECK(std::fabs(mean_shared - expected) <= 0.02 * expected);
        // Measured 0.05-0.07x the plain estimator's squared deviation (rms 0.08 against 0.33-0.37).
        CHECK(spread_shared < 0.2 * spread_plain);
    }
}

TEST_CASE("pathtrace: light_paths results depend on each light alone, not its block or the threads") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = room_with_box();
    const auto sensors = room_sensors();
    const auto lights = room_lights();
    auto a = make(reg, "pathtrace", {{"samples", "16"}, {"light_paths", "64"}, {"threads", "1"}}, scene, sensors);
    auto b = make(reg, "pathtrace", {{"samples", "16"}, {"light_paths", "64"}, {"threads", "3"}}, scene, sensors);
    const TraceResult all = run(*a, lights, sensors.size());
    const TraceResult all_b = run(*b, lights, sensors.size());
    CHECK(all.value == all_b.value);
    // Light 5 alone gives its column of the block, bit for bit.
    const std::vector<Vec3> one = {lights[5]};
    const TraceResult single = run(*a, one, sensors.size());
    const size_t n3 = 3 * sensors.size();
    CHECK(std::equal(single.value.begin(), single.value.end(), all.value.begin() + std::ptrdiff_t(5 * n3)));
    // And light paths change the answer only by noise: the room's total within 3 % of without.
    auto plain = make(reg, "pathtrace", {{"samples", "16"}, {"threads", "1"}}, scene, sensors);
    const TraceResult p = run(*plain, lights, sensors.size());
    double t_mis = 0, t_plain = 0;
    for (size_t e = 0; e < all.value.size(); ++e) {
        t_mis += all.value[e];
        t_plain += p.value[e];
    }
    CHECK(t_mis == doctest::Approx(t_plain).epsilon(0.03));
}

TEST_CASE("pathtrace: light_connections (light-side later bounces, MIS) keep the furnace's analytic terms, and quiet a box lit 5 cm under its ceiling") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    SUBCASE("furnace: a light 5 cm from the wall, 2 and 3 bounces") {
        const ilp::Rgb albedo{0.5f, 0.3f, 0.8f};
        const float radius = 2.0f;
        Mesh mesh = icosphere(4, radius, albedo, true);
        ilp::Scene scene = mesh.scene();
        const double area = total_area(scene);
        const std::vector<ilp::SensorPoint> sensors = facet_sensors(scene, 61);
        const std::vector<Vec3> lights = {{0.0f, radius - 0.05f, 0.0f}};
        auto direct = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
        const TraceResult d = run(*direct, lights, sensors.size());
        for (const std::string bounces : {"2", "3"}) {
            CAPTURE(bounces);
            const ilp::EstimatorOptions base = {{"bounces", bounces}, {"samples", "128"}, {"seed", "5"},
                                                {"light_paths", "1024"}};
            auto before = make(reg, "pathtrace", base, scene, sensors);
            ilp::EstimatorOptions with = base;
            with.emplace_back("light_connections", "1");
            auto after = make(reg, "pathtrace", with, scene, sensors);
            const TraceResult b = run(*before, lights, sensors.size()), a = run(*after, lights, sensors.size());
            for (int ch = 0; ch < 3; ++ch) {
                CAPTURE(ch);
                const double rho = albedo[ch];
                const double expected = (rho + rho * rho + (bounces[0] == '3' ? rho * rho * rho : 0.0)) / area;
                double sum = 0, spread_after = 0, spread_before = 0;
                for (size_t s = 0; s < sensors.size(); ++s) {
                    const double ia = double(a.value[3 * s + ch]) - d.value[3 * s + ch];
                    const double ib = double(b.value[3 * s + ch]) - d.value[3 * s + ch];
                    sum += ia;
                    spread_after += (ia - expected) * (ia - expected);
                    spread_before += (ib - expected) * (ib - expected);
                }
                const double n = double(sensors.size()), mean = sum / n;
                MESSAGE("bounces " << bounces << " ch " << ch << ": indirect mean " << mean / expected
                                   << " x expected; rms deviation " << std::sqrt(spread_after / n) / expected
                                   << " with light_connections=1, " << std::sqrt(spread_before / n) / expected
                                   << " without");
                // Unbiased: the mean over the sensors within its own noise (rms / sqrt(n), 3 sigma),
                // plus 0.1 % for the sphere's facets (the analytic term is a true sphere's; measured
                // +0.04 to +0.05 %).
                CHECK(std::fabs(mean - expected) <= 3.0 * std::sqrt(spread_after / n / n) + 1e-3 * expected);
                // The same gather paths: the later bounces' light-side strategy lowers the spread.
                CHECK(spread_after < 0.5 * spread_before);
            }
        }
    }
    SUBCASE("box: a light 5 cm under the ceiling, floor and wall sensors over seeds") {
        Mesh mesh;
        const uint32_t walls = mesh.material({0.8f, 0.7f, 0.6f});
        mesh.box({0, 0, 0}, {4, 2.6f, 3}, walls);
        const ilp::Scene scene = mesh.scene();
        std::vector<ilp::SensorPoint> sensors;
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 4; ++j) sensors.push_back({{0.3f + 0.68f * i, 1e-3f, 0.3f + 0.8f * j}, {0, 1, 0}});
        for (int i = 0; i < 6; ++i) sensors.push_back({{3.999f, 0.3f + 0.35f * i, 0.4f + 0.4f * i}, {-1, 0, 0}});
        // One light in the open, one 15 cm from two walls (as mounted designs have them).
        const std::vector<Vec3> lights = {{1.1f, 2.55f, 0.9f}, {3.85f, 2.55f, 2.85f}};
        const size_t n = sensors.size();
        constexpr int kSeeds = 6;
        // Per sensor over the seeds: the mean and the variance of the indirect term (green).
        auto spread = [&](const ilp::EstimatorOptions& options, std::vector<double>& mean, std::vector<double>& var) {
            mean.assign(n, 0.0);
            var.assign(n, 0.0);
            std::vector<std::vector<double>> x(n);
            for (int seed = 1; seed <= kSeeds; ++seed) {
                ilp::EstimatorOptions o = options;
                o.emplace_back("seed", std::to_string(seed));
                auto est = make(reg, "pathtrace", o, scene, sensors);
                const TraceResult r = run(*est, lights, n);
                for (size_t s = 0; s < n; ++s) x[s].push_back(r.value[3 * s + 1] + r.value[3 * (n + s) + 1]);
            }
            for (size_t s = 0; s < n; ++s) {
                for (double v : x[s]) mean[s] += v / kSeeds;
                for (double v : x[s]) var[s] += (v - mean[s]) * (v - mean[s]) / (kSeeds - 1);
            }
        };
        const ilp::EstimatorOptions before = {{"samples", "256"}, {"light_paths", "1024"}};
        ilp::EstimatorOptions after = before;
        after.emplace_back("light_connections", "1");
        std::vector<double> mb, vb, ma, va;
        spread(before, mb, vb);
        spread(after, ma, va);
        double var_before = 0, var_after = 0, diff = 0, diff_var = 0, total = 0;
        for (size_t s = 0; s < n; ++s) {
            var_before += vb[s];
            var_after += va[s];
            diff += ma[s] - mb[s];
            diff_var += (va[s] + vb[s]) / kSeeds;
            total += mb[s];
        }
        MESSAGE("box: summed variance " << var_after << " with light_connections=1, " << var_before << " without; "
                                        << "difference of the summed means " << diff / total << " of the total, "
                                        << std::sqrt(diff_var) / total << " its standard error");
        // Both unbiased: the summed means agree within 4 standard errors (each sensor's estimate
        // over the seeds is independent; the sensors' errors are summed as if independent).
        CHECK(std::fabs(diff) <= 4.0 * std::sqrt(diff_var));
        // And with the plain gather estimator (no light paths, no sharing) at 64x the paths,
        // within 4 of its reported standard errors (sensors independent, share=1).
        auto plain = make(reg, "pathtrace",
                          {{"samples", "16384"}, {"share", "1"}, {"adaptive", "0"}, {"low_discrepancy", "0"}, {"seed", "9"}},
                          scene, sensors);
        const TraceResult p = run(*plain, lights, n);
        double plain_total = 0, plain_var = 0, after_total = 0, after_var = 0;
        for (size_t s = 0; s < n; ++s) {
            for (size_t l = 0; l < lights.size(); ++l) {
                plain_total += p.value[3 * (l * n + s) + 1];
                plain_var += double(p.error[3 * (l * n + s) + 1]) * p.error[3 * (l * n + s) + 1];
            }
            after_total += ma[s];
            after_var += va[s] / kSeeds;
        }
        MESSAGE("box: summed mean " << after_total << " with light_connections=1 (" << kSeeds << " seeds x 256 paths), "
                                    << plain_total << " +- " << std::sqrt(plain_var) << " plain at 16384 paths");
        CHECK(std::fabs(after_total - plain_total) <= 4.0 * std::sqrt(plain_var + after_var));
        // Lower variance at the same gather and light paths.
        CHECK(var_after < 0.5 * var_before);
        // Bit for bit the same whatever the threads, and light 0 alone equals its column in a
        // block of nine (eight-light packets, then one-light ones).
        ilp::EstimatorOptions t1 = after, t3 = after;
        t1.emplace_back("threads", "1");
        t3.emplace_back("threads", "3");
        std::vector<Vec3> many(9, lights[0]);
        for (size_t l = 1; l < many.size(); ++l) many[l] = {0.4f + 0.35f * float(l), 2.55f - 0.2f * float(l % 3), 1.5f};
        auto e1 = make(reg, "pathtrace", t1, scene, sensors), e3 = make(reg, "pathtrace", t3, scene, sensors);
        const TraceResult all1 = run(*e1, many, n), all3 = run(*e3, many, n);
        CHECK(all1.value == all3.value);
        for (size_t l : {size_t(0), size_t(8)}) {
            const TraceResult one = run(*e1, {many[l]}, n);
            CHECK(std::equal(one.value.begin(), one.value.end(), all1.value.begin() + std::ptrdiff_t(l * 3 * n)));
        }
        // light_connections without light paths has nothing to connect to: a clear error.
        CHECK_THROWS(reg.create("pathtrace", {{"light_connections", "1"}}));
    }
}

namespace {

// Two 4 x 3 x 3 rooms side by side, joined by a 1 m wide, 2 m high door in the corner of the
// shared wall at x = 4 (a single two-sided sheet).
ilp::Scene door_rooms() {
    Mesh mesh;
    uint32_t walls = mesh.material({0.8f, 0.7f, 0.6f});
    mesh.box({0, 0, 0}, {8, 3, 3}, walls);
    mesh.quad({4, 0, 1}, {4, 3, 1}, {4, 3, 3}, {4, 0, 3}, walls);
    mesh.quad({4, 2, 0}, {4, 3, 0}, {4, 3, 1}, {4, 2, 1}, walls);
    return mesh.scene();
}

// Floor of room B away from the door: every line from the light at (3, 1.5, 1.3) crosses
// x = 4 at z > 1.2 and hits the wall.
std::vector<ilp::SensorPoint> hidden_sensors() {
    std::vector<ilp::SensorPoint> s;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 3; ++j) s.push_back({{4.6f + 0.4f * i, 1e-3f, 2.1f + 0.35f * j}, {0, 1, 0}});
    return s;
}

}  // namespace

TEST_CASE("pathtrace: light reaching a room only through a door, error falls like 1/sqrt(N)") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = door_rooms();
    const auto sensors = hidden_sensors();
    const std::vector<Vec3> lights = {{3.0f, 1.5f, 1.3f}};
    const size_t ns = sensors.size();

    auto direct = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
    TraceResult d = run(*direct, lights, ns);
    for (float x : d.value) CHECK(x == 0.0f);  // no line of sight, exactly

    auto reference = make(reg, "pathtrace", {{"samples", "16384"}, {"seed", "999"}}, scene, sensors);
    TraceResult ref = run(*reference, lights, ns);
    for (size_t i = 0; i < ref.value.size(); ++i) {
        CHECK(ref.value[i] > 0.0f);  // light does get round the corner
        CHECK(ref.error[i] < 0.05f * ref.value[i]);
    }

    // RMS error against the reference over sensors, channels and independent seeds. Its expected
    // square is sigma^2 (1/N + 1/16384), so the ratio between N = 16 and N = 256 is about 3.97.
    auto rms = [&](int samples, double& reported) {
        double e2 = 0, s2 = 0;
        size_t count = 0;
        for (int seed = 1; seed <= 6; ++seed) {
            auto est = make(reg, "pathtrace",
                            {{"samples", std::to_string(samples)}, {"seed", std::to_string(seed)}},
                            scene, sensors);
            TraceResult r = run(*est, lights, ns);
            for (size_t i = 0; i < r.value.size(); ++i) {
                const double rel = (double(r.value[i]) - ref.value[i]) / ref.value[i];
                e2 += rel * rel;
                s2 += std::pow(double(r.error[i]) / ref.value[i], 2);
                ++count;
            }
        }
        reported = std::sqrt(s2 / double(count));
        return std::sqrt(e2 / double(count));
    };
    double reported16 = 0, reported256 = 0;
    const double e16 = rms(16, reported16), e256 = rms(256, reported256);
    MESSAGE("relative RMS error: N=16 " << e16 << " (reported " << reported16 << "), N=256 "
                                        << e256 << " (reported " << reported256
                                        << "), ratio " << e16 / e256 << " (expected ~3.97)");
    CHECK(e16 / e256 > 2.5);
    CHECK(e16 / e256 < 6.5);
    // The reported standard error describes the actual error.
    CHECK(e256 / reported256 > 0.6);
    CHECK(e256 / reported256 < 1.6);
}

TEST_CASE("pathtrace: a pure function of the seed, whatever the tiling, threads or cache") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = room_with_box();
    const auto sensors = room_sensors();
    const auto lights = room_lights();
    const size_t ns = sensors.size(), nl = lights.size();
    const ilp::EstimatorOptions base = {{"samples", "16"}, {"bounces", "3"}, {"seed", "42"}};
    auto with = [&](ilp::EstimatorOptions extra) {
        ilp::EstimatorOptions o = base;
        o.insert(o.end(), extra.begin(), extra.end());
        return o;
    };

    auto a = make(reg, "pathtrace", with({{"threads", "2"}}), scene, sensors);
    const TraceResult whole = run(*a, lights, ns);

    SUBCASE("same seed, new instance, one thread") {
        auto b = make(reg, "pathtrace", with({{"threads", "1"}}), scene, sensors);
        const TraceResult r = run(*b, lights, ns);
        CHECK(r.value == whole.value);
        CHECK(r.error == whole.error);
    }
    SUBCASE("paths re-traced per block instead of cached") {
        auto b = make(reg, "pathtrace", with({{"threads", "3"}, {"max_cache_mb", "0"}}), scene, sensors);
        const TraceResult r = run(*b, lights, ns);
        CHECK(r.value == whole.value);
        CHECK(r.error == whole.error);
    }
    SUBCASE("blocks of 13 lights x 37 sensors (other packet mates for every light)") {
        std::vector<float> value(whole.value.size()), error(whole.error.size());
        for (size_t l0 = 0; l0 < nl; l0 += 13)
            for (size_t s0 = 0; s0 < ns; s0 += 37) {
                const size_t l1 = std::min(nl, l0 + 13), s1 = std::min(ns, s0 + 37);
                const size_t bl = l1 - l0, bs = s1 - s0;
                std::vector<float> v(bl * bs * 3), e(bl * bs * 3);
                a->estimate(lights.data() + l0, bl, s0, s1, v.data(), e.data());
                for (size_t l = 0; l < bl; ++l)
                    for (size_t s = 0; s < bs; ++s)
                        for (int c = 0; c < 3; ++c) {
                            value[((l0 + l) * ns + s0 + s) * 3 + c] = v[(l * bs + s) * 3 + c];
                            error[((l0 + l) * ns + s0 + s) * 3 + c] = e[(l * bs + s) * 3 + c];
                        }
            }
        CHECK(value == whole.value);
        CHECK(error == whole.error);
    }
    SUBCASE("one light per call, as refinement asks, equals the whole block") {
        // Blocks of fewer than 8 lights take another packet layout (8 vertices per packet).
        std::vector<float> v(ns * 3), e(ns * 3);
        for (size_t l = 0; l < nl; ++l) {
            a->estimate(&lights[l], 1, 0, ns, v.data(), e.data());
            for (size_t i = 0; i < ns * 3; ++i) {
                REQUIRE(v[i] == whole.value[l * ns * 3 + i]);
                REQUIRE(e[i] == whole.error[l * ns * 3 + i]);
            }
        }
    }
    SUBCASE("a moved light changes only its own column, smoothly") {
        // Common random numbers: the same paths serve every light position, so a 1 mm move
        // changes the estimate by about as much as it changes the exact answer.
        std::vector<Vec3> moved = lights;
        moved[3] = moved[3] + Vec3{1e-3f, 0, 0};
        const TraceResult r = run(*a, moved, ns);
        for (size_t l = 0; l < nl; ++l)
            for (size_t i = 0; i < ns * 3; ++i) {
                const float x = r.value[l * ns * 3 + i], y = whole.value[l * ns * 3 + i];
                if (l != 3) {
                    REQUIRE(x == y);
                } else {
                    CHECK(std::fabs(x - y) <= 0.01f * std::max(y, 1e-4f));
                }
            }
    }
    SUBCASE("a different seed gives different paths") {
        auto b = make(reg, "pathtrace", {{"samples", "16"}, {"bounces", "3"}, {"seed", "43"}}, scene, sensors);
        const TraceResult r = run(*b, lights, ns);
        CHECK(r.value != whole.value);
        // ... estimating the same thing: the totals over all entries agree closely.
        double sum_a = 0, sum_b = 0;
        for (size_t i = 0; i < r.value.size(); ++i) sum_a += whole.value[i], sum_b += r.value[i];
        CHECK(std::fabs(sum_b - sum_a) < 0.05 * sum_a);
    }
}

TEST_CASE("pathtrace: light_radius bounds the near-light spike and only the indirect term") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = room_with_box();
    const auto sensors = room_sensors();
    // A light 1 cm under the ceiling: path vertices next to it see 1/d^2 spikes.
    const std::vector<Vec3> lights = {{1.0f, 2.99f, 1.0f}, {4.5f, 2.0f, 3.0f}};
    const size_t ns = sensors.size();
    auto direct = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
    auto unbiased = make(reg, "pathtrace", {{"samples", "64"}}, scene, sensors);
    auto clamped = make(reg, "pathtrace", {{"samples", "64"}, {"light_radius", "0.25"}}, scene, sensors);
    const TraceResult d = run(*direct, lights, ns), u = run(*unbiased, lights, ns), c = run(*clamped, lights, ns);
    double worst_u = 0, worst_c = 0;
    for (size_t i = 0; i < ns * 3; ++i) {  // the near-ceiling light
        // Clamping only lowers path contributions, never the exact direct term.
        CHECK(c.value[i] <= u.value[i] * (1 + 1e-6f));
        CHECK(c.value[i] >= d.value[i]);
        worst_u = std::max(worst_u, double(u.error[i]) / (u.value[i] - d.value[i] + 1e-12));
        worst_c = std::max(worst_c, double(c.error[i]) / (c.value[i] - d.value[i] + 1e-12));
    }
    MESSAGE("light 1 cm below the ceiling, worst relative std error of the indirect term: "
            << worst_u << " unbiased, " << worst_c << " with light_radius=0.25");
    CHECK(worst_c < worst_u);
}

TEST_CASE("pathtrace: adaptive gives the room lit only through a door more paths: lower error there at the same total, unbiased") {
    // Room A's floor (80 sensors, the light's room) and room B's hidden floor (24 sensors, light
    // only through the door): the entries of B are all indirect, their relative error the
    // largest. The allocation (path_allocation.hpp) sees no light, only its proxy lights, most of
    // which room B's sensors see through the door only.
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = door_rooms();
    std::vector<ilp::SensorPoint> sensors;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 8; ++j) sensors.push_back({{0.2f + 0.4f * i, 1e-3f, 0.2f + 0.37f * j}, {0, 1, 0}});
    const size_t hidden_begin = sensors.size();
    for (const auto& s : hidden_sensors()) sensors.push_back(s);
    const size_t ns = sensors.size();
    const std::vector<Vec3> lights = {{3.0f, 1.5f, 1.3f}};

    auto reference = make(reg, "pathtrace",
                          {{"samples", "16384"}, {"seed", "999"}, {"share", "1"}, {"low_discrepancy", "0"}, {"adaptive", "0"}},
                          scene, sensors);
    const TraceResult ref = run(*reference, lights, ns);
    for (size_t i = 0; i < ref.value.size(); ++i) REQUIRE(ref.value[i] > 0.0f);

    struct Errors {
        double hidden_rms = 0, lit_rms = 0, worst = 0, signed_mean = 0, signed_se = 0;
    };
    // Over 8 seeds: relative RMS error of room B's and room A's entries, the mean over seeds of
    // the worst sensor's, and the signed mean over room B with its standard error.
    auto measure = [&](const ilp::EstimatorOptions& options) {
        Errors e;
        double h2 = 0, l2 = 0, sum = 0, sum2 = 0;
        size_t hn = 0, ln = 0;
        const int seeds = 8;
        for (int seed = 1; seed <= seeds; ++seed) {
            ilp::EstimatorOptions o = options;
            o.push_back({"seed", std::to_string(seed)});
            auto est = make(reg, "pathtrace", o, scene, sensors);
            const TraceResult r = run(*est, lights, ns);
            double worst = 0, seed_sum = 0;
            for (size_t s = 0; s < ns; ++s) {
                double v = 0, w = 0;
                for (int c = 0; c < 3; ++c) v += r.value[3 * s + c], w += ref.value[3 * s + c];
                const double rel = (v - w) / w;
                worst = std::max(worst, std::fabs(rel));
                if (s >= hidden_begin) {
                    h2 += rel * rel, ++hn;
                    seed_sum += rel;
                } else {
                    l2 += rel * rel, ++ln;
                }
            }
            e.worst += worst / seeds;
            seed_sum /= double(ns - hidden_begin);
            sum += seed_sum;
            sum2 += seed_sum * seed_sum;
        }
        e.hidden_rms = std::sqrt(h2 / double(hn));
        e.lit_rms = std::sqrt(l2 / double(ln));
        e.signed_mean = sum / seeds;
        e.signed_se = std::sqrt(std::max(0.0, sum2 / seeds - e.signed_mean * e.signed_mean) / (seeds - 1));
        return e;
    };
    // The same total: 32 paths per sensor plus 100 % extra, against 64 each.
    const Errors uniform = measure({{"samples", "64"}, {"adaptive", "0"}});
    const Errors adaptive = measure({{"samples", "32"}, {"adaptive", "100"}});
    MESSAGE("relative RMS error, room B (through the door): uniform 64 " << uniform.hidden_rms << ", adaptive 32+100 % "
            << adaptive.hidden_rms << "; room A: " << uniform.lit_rms << ", " << adaptive.lit_rms
            << "; worst sensor (mean over seeds): " << uniform.worst << ", " << adaptive.worst
            << "; room B signed mean " << uniform.signed_mean << " +- " << uniform.signed_se << ", "
            << adaptive.signed_mean << " +- " << adaptive.signed_se);
    CHECK(adaptive.hidden_rms < 0.8 * uniform.hidden_rms);
    CHECK(adaptive.worst < uniform.worst);
    // Room A gave up paths for it: its error may grow, within the direct term's shelter.
    CHECK(adaptive.lit_rms < 2.0 * uniform.lit_rms);
    // Unbiased: room B's signed mean within 3 standard errors (over seeds) of 0, and small.
    CHECK(std::fabs(adaptive.signed_mean) <= 3.0 * adaptive.signed_se + 2e-3);
    CHECK(std::fabs(adaptive.signed_mean) < 0.02);
    // The allocation and the results are a function of the seed, not of the threads or the cache.
    auto a = make(reg, "pathtrace", {{"samples", "32"}, {"adaptive", "100"}, {"seed", "5"}, {"threads", "1"}}, scene, sensors);
    auto b = make(reg, "pathtrace", {{"samples", "32"}, {"adaptive", "100"}, {"seed", "5"}, {"threads", "3"}, {"max_cache_mb", "0"}},
                  scene, sensors);
    const TraceResult ra = run(*a, lights, ns), rb = run(*b, lights, ns);
    CHECK(ra.value == rb.value);
    CHECK(ra.error == rb.error);
}
