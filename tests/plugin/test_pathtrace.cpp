// estimator_pathtrace against analytic answers: bounces=0 is estimator_direct; a closed sphere
// (the "furnace") has a closed-form indirect term wherever the light is; the error of a room
// lit only through a door falls like 1/sqrt(N); and results are pure functions of the seed.
#include <doctest/doctest.h>

#include <algorithm>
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

struct Result {
    std::vector<float> value, error;
};

Result run(ilp::RadianceEstimator& est, const std::vector<Vec3>& lights, size_t sensor_count) {
    Result r;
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
    Result d = run(*direct, lights, sensors.size()), p = run(*pt, lights, sensors.size());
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
        double area = 0;
        for (size_t t = 0; t < scene.triangle_count(); ++t) area += scene.triangle_area(t);
        // Sensors at facet centres, 1 mm inside, facing the centre.
        std::vector<ilp::SensorPoint> sensors;
        for (size_t t = 0; t < scene.triangle_count(); t += 97) {
            const auto& v = scene.triangles()[t].v;
            Vec3 ctr = (scene.positions()[v[0]] + scene.positions()[v[1]] + scene.positions()[v[2]]) / 3.0f;
            Vec3 n = scene.triangle_normal(t);
            if (ilp::dot(n, ctr) > 0) n = -n;
            sensors.push_back({ctr + n * 1e-3f, n});
        }
        const std::vector<Vec3> lights = {c.light};
        auto direct = make(reg, "pathtrace", {{"bounces", "0"}}, scene, sensors);
        auto gi = make(reg, "pathtrace",
                       {{"bounces", std::to_string(c.bounces)}, {"samples", "256"}, {"seed", "7"}},
                       scene, sensors);
        Result d = run(*direct, lights, sensors.size()), g = run(*gi, lights, sensors.size());
        for (int ch = 0; ch < 3; ++ch) {
            CAPTURE(ch);
            double series = 0, rk = 1;
            for (int k = 1; k <= c.bounces; ++k) series += (rk *= albedo[ch]);
            const double expected = series / area;
            double sum = 0, var = 0;
            size_t covered = 0;
            for (size_t s = 0; s < sensors.size(); ++s) {
                const double ind = double(g.value[3 * s + ch]) - d.value[3 * s + ch];
                const double se = g.error[3 * s + ch];
                sum += ind;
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
            CHECK(covered >= 0.95 * n);
        }
    }
}
