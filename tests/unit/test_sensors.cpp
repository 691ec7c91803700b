// Sensor sampling: where the measurement points go, which side they measure, and how they are
// spread over the selected surfaces.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"
#include "unit/test_strings.hpp"

#include "unit/test_goal_builder.inc"

using ilp::Goal;
using ilp::Vec3;

namespace {

std::string error_of(const ilp::Scene& scene, const Goal& goal) {
    try {
        ilp::sample_sensors(scene, goal);
    } catch (const ilp::Error& e) {
        return e.what();
    }
    return "";
}

using ilp_test_strings::contains;

}  // namespace

TEST_CASE("sensors: land only on the triangles the region selects") {
    ilp::Scene room = ilp_test_goal::box_room(false, true);
    Goal g = Goal::parse(R"({"sensors": 300, "regions": [
        {"name": "floor", "group": "floor_room", "target": 100},
        {"name": "cube top", "material": "furniture", "facing": "up", "target": 5, "sensors": 50,
         "box": {"min": [0, 0.5, 0], "max": [4, 2, 3]}},
        {"name": "walls in box", "material": "wall", "facing": "horizontal",
         "box": {"min": [-1, -1, -1], "max": [5, 3, 0.5]}, "target": 7, "sensors": 40}]})");
    auto sensors = ilp::sample_sensors(room, g);
    std::map<uint32_t, int> per_region;
    for (const auto& s : sensors) {
        ++per_region[s.region];
        const auto& tri = room.triangles()[s.triangle];
        const std::string& group = room.groups()[tri.group];
        const std::string& mat = room.materials()[tri.material].name;
        if (s.region == 0) {
            CHECK(group == "floor_room");
            CHECK(s.position.y == doctest::Approx(1e-3).epsilon(1e-3));  // floor at 0, offset 0.001
            CHECK(s.target == ilp::Rgb(100));
        } else if (s.region == 1) {
            CHECK(mat == "furniture");
            // facing compares the unoriented normal, so the box keeps the bottom face out
            CHECK(s.position.y == doctest::Approx(1.001));
            CHECK(s.normal.y == doctest::Approx(1));
            CHECK(s.position.x >= 1.0f);
            CHECK(s.position.x <= 2.0f);
        } else {
            CHECK(mat == "wall");
            CHECK(s.position.z < 0.01f);  // only the z = 0 wall has its centroid in the box
            CHECK(s.normal.z == doctest::Approx(1));  // measured towards the room
            CHECK(s.target == ilp::Rgb(7));
        }
    }
    CHECK(per_region[0] == 300);
    CHECK(per_region[1] == 50);
    CHECK(per_region[2] == 40);
}

TEST_CASE("sensors: uniform by area (1:3 triangles, equal-area strata)") {
    // Two separate floor triangles with areas 1 and 3.
    ilp_test_goal::Builder b;
    b.quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, "floor", "a");   // area 1 (two triangles)
    b.quad({2, 0, 0}, {2, 0, 1}, {5, 0, 1}, {5, 0, 0}, "floor", "b");   // area 3
    ilp::Scene s = b.scene();
    Goal g = Goal::parse(R"({"sensors": 4000, "seed": 11, "regions": [{"material": "floor", "target": 1}]})");
    auto sensors = ilp::sample_sensors(s, g);
    REQUIRE(sensors.size() == 4000);
    int in_a = 0;
    for (const auto& x : sensors) in_a += x.position.x < 1.5f ? 1 : 0;
    // Binomial(4000, 1/4) has sd 27; stratification makes it far tighter, but allow 3 sd.
    CHECK(std::abs(in_a - 1000) <= 82);

    // Chi-square over 10 x 10 equal-area cells of the 3 x 1 quad: a uniform density gives
    // chi2 ~ 99 dof (mean 99, sd 14); a density off by 20% between halves gives > 400.
    std::vector<int> cells(100, 0);
    int n = 0;
    for (const auto& x : sensors) {
        if (x.position.x < 1.5f) continue;
        int i = std::min(9, int((x.position.x - 2) / 0.3f)), j = std::min(9, int(x.position.z / 0.1f));
        ++cells[size_t(i * 10 + j)];
        ++n;
    }
    double expected = n / 100.0, chi2 = 0;
    for (int c : cells) chi2 += (c - expected) * (c - expected) / expected;
    CHECK(chi2 < 99 + 4 * 14);
    // every sensor lies on the surface, offset straight up
    for (const auto& x : sensors) {
        CHECK(x.position.y == doctest::Approx(1e-3));
        CHECK(x.normal.y > 0.999f);
    }
}

TEST_CASE("sensors: deterministic for a seed, different for another") {
    ilp::Scene room = ilp_test_goal::box_room(false, true);
    Goal g = Goal::load(std::string(ILP_SOURCE_DIR) + "/tests/data/goals/box-room-floor.json");
    auto a = ilp::sample_sensors(room, g), b = ilp::sample_sensors(room, g);
    REQUIRE(a.size() == b.size());
    REQUIRE(a.size() == 240);  // 200 shared by the floor + 40 explicit on the walls
    bool same = true;
    for (size_t i = 0; i < a.size(); ++i) same = same && a[i].position == b[i].position && a[i].triangle == b[i].triangle;
    CHECK(same);
    g.seed = 4;
    auto c = ilp::sample_sensors(room, g);
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ += a[i].position != c[i].position;
    CHECK(differ > a.size() * 9 / 10);
}

TEST_CASE("sensors: the auto side faces into a closed room for either winding") {
    for (bool flip : {false, true}) {
        CAPTURE(flip);
        ilp::Scene room = ilp_test_goal::box_room(flip, false);
        // no facing: the side comes from the ray test alone
        Goal g = Goal::parse(R"({"sensors": 100, "offset": 0.01, "regions": [
            {"group": "floor_room", "target": 1}, {"group": "ceiling_room", "target": 1},
            {"group": "walls_room", "target": 1}]})");
        for (const auto& s : ilp::sample_sensors(room, g)) {
            Vec3 c{2, 1.25f, 1.5f};  // room centre: every measured side looks towards it
            Vec3 surface = s.position - s.normal * 0.01f;
            CHECK(dot(s.normal, c - surface) > 0);
            if (s.region == 0) {
                CHECK(s.normal.y == doctest::Approx(1));
                CHECK(s.position.y == doctest::Approx(0.01));
            }
        }
        // An explicit side follows the winding even when it is wrong.
        Goal front = Goal::parse(R"({"sensors": 10, "regions": [{"group": "floor_room", "side": "front", "target": 1}]})");
        for (const auto& s : ilp::sample_sensors(room, front)) CHECK(s.normal.y == doctest::Approx(flip ? -1 : 1));
        // facing names the side regardless of the winding
        Goal up = Goal::parse(R"({"sensors": 10, "regions": [{"group": "floor_room", "facing": "up", "target": 1}]})");
        for (const auto& s : ilp::sample_sensors(room, up)) CHECK(s.normal.y == doctest::Approx(1));
    }
}

TEST_CASE("sensors: painted targets interpolate the vertex colours") {
    ilp_test_goal::Builder b;
    // one triangle with red, green, blue corners; one all-black (unpainted) triangle
    b.p = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {3, 0, 0}, {3, 0, 1}, {4, 0, 0}};
    b.t = {{{0, 1, 2}, 0, 0}, {{3, 4, 5}, 0, 0}};
    b.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    ilp::Scene s = b.scene("painted.ply");
    Goal g = Goal::parse(R"({"type": "painted", "sensors": 200, "paint_scale": 100, "unpainted": [0, 0, 0]})");
    auto sensors = ilp::sample_sensors(s, g);
    REQUIRE(sensors.size() == 200);
    for (const auto& x : sensors) {
        CHECK(x.triangle == 0);  // the unpainted triangle is no goal
        // red weight is the barycentric of vertex 0 = 1 - x - z; green = z; blue = x
        float px = x.position.x, pz = x.position.z;
        CHECK(x.target.r == doctest::Approx(100 * (1 - px - pz)).epsilon(1e-3));
        CHECK(x.target.g == doctest::Approx(100 * pz).epsilon(1e-3));
        CHECK(x.target.b == doctest::Approx(100 * px).epsilon(1e-3));
        CHECK(x.target.r + x.target.g + x.target.b == doctest::Approx(100).epsilon(1e-4));
    }
    // without "unpainted" both triangles are goals
    Goal all = Goal::parse(R"({"type": "painted", "sensors": 200})");
    std::set<uint32_t> tris;
    for (const auto& x : ilp::sample_sensors(s, all)) tris.insert(x.triangle);
    CHECK(tris.size() == 2);
    // a scene without colours is refused, naming it
    ilp::Scene plain = ilp_test_goal::box_room(false, false);
    std::string e = error_of(plain, all);
    CHECK(contains(e, "vertex colours"));
    CHECK(contains(e, "test-scene.obj"));
}

TEST_CASE("sensors: unknown names list the existing ones, empty regions are named") {
    ilp::Scene room = ilp_test_goal::box_room(false, true);
    std::string e = error_of(room, Goal::parse(R"({"regions": [{"name": "kitchen", "material": "flor", "target": 1}]})", "k.json"));
    CHECK(contains(e, "k.json"));
    CHECK(contains(e, "kitchen"));
    CHECK(contains(e, "unknown material 'flor'"));
    CHECK(contains(e, "'floor'"));
    CHECK(contains(e, "'furniture'"));
    e = error_of(room, Goal::parse(R"({"regions": [{"group": "floor_kitchen", "target": 1}]})"));
    CHECK(contains(e, "unknown group 'floor_kitchen'"));
    CHECK(contains(e, "'floor_room'"));
    e = error_of(room, Goal::parse(R"({"regions": [{"target": 1}, {"name": "nothing here", "material": "floor",
        "box": {"min": [10, 10, 10], "max": [11, 11, 11]}, "target": 1}]})"));
    CHECK(contains(e, "regions[1] \"nothing here\" selects no triangles"));
    e = error_of(room, Goal::parse(R"({"regions": [{"material": "floor", "facing": "+x", "facing_tolerance": 5, "target": 1}]})"));
    CHECK(contains(e, "selects no triangles"));
}

TEST_CASE("sensors: counts are shared by area, each region gets at least one") {
    ilp::Scene room = ilp_test_goal::box_room(false, true);
    // room floor 12 m^2 (the cube stands on it, the floor is not cut), cube top 1 m^2
    Goal g = Goal::parse(R"({"sensors": 130, "regions": [
        {"group": "floor_room", "target": 1}, {"material": "furniture", "facing": "up", "target": 1,
         "box": {"min": [0, 0.5, 0], "max": [4, 2, 3]}}, {"group": "walls_room", "facing": "+x", "target": 1, "sensors": 7}]})");
    std::map<uint32_t, int> n;
    for (const auto& s : ilp::sample_sensors(room, g)) ++n[s.region];
    CHECK(n[0] == 120);
    CHECK(n[1] == 10);
    CHECK(n[2] == 7);
    g.sensor_count = 1;
    n.clear();
    for (const auto& s : ilp::sample_sensors(room, g)) ++n[s.region];
    CHECK(n[0] == 1);
    CHECK(n[1] == 1);
}

namespace {

// In-process estimator with the closed-form direct irradiance of an unoccluded unit-flux light.
class AnalyticEstimator : public ilp::RadianceEstimator {
public:
    const ilp::EstimatorInfo& info() const override { return info_; }
    void set_scene(const ilp::Scene&) override {}
    void set_sensors(const std::vector<ilp::SensorPoint>& s) override { sensors_ = s; }
    size_t sensor_count() const override { return sensors_.size(); }
    void estimate(const Vec3* lights, size_t n, size_t b, size_t e, float* out, float*) override {
        for (size_t l = 0; l < n; ++l)
            for (size_t i = b; i < e; ++i) {
                Vec3 w = lights[l] - sensors_[i].position;
                float d2 = dot(w, w);
                float v = std::max(0.0f, dot(sensors_[i].normal, w) / std::sqrt(d2)) / (4 * 3.14159265f * d2);
                for (int c = 0; c < 3; ++c) out[(l * (e - b) + (i - b)) * 3 + size_t(c)] = v * float(c + 1);
            }
    }

private:
    ilp::EstimatorInfo info_{"analytic", "1", "", 0, 0, "", ""};
    std::vector<ilp::SensorPoint> sensors_;
};

}  // namespace

TEST_CASE("sensors: ground-truth targets are the flux-weighted sum of unit-light irradiance") {
    ilp::Scene room = ilp_test_goal::box_room(false, false);
    Goal g = Goal::parse(R"({"type": "ground_truth", "sensors": 50, "unit": "lx",
        "lights": [{"position": [1, 2, 1], "flux": 1000}, {"position": [3, 2, 2], "flux": [0, 100, 10]}],
        "regions": [{"group": "floor_room"}]})");
    auto sensors = ilp::sample_sensors(room, g);
    for (const auto& s : sensors) CHECK(s.target == ilp::Rgb(0));
    AnalyticEstimator est;
    ilp::apply_ground_truth(g, est, sensors);
    CHECK(est.sensor_count() == 50);
    for (const auto& s : sensors) {
        auto e = [&](Vec3 l) {
            Vec3 w = l - s.position;
            float d2 = dot(w, w);
            return std::max(0.0f, w.y / std::sqrt(d2)) / (4 * 3.14159265f * d2);
        };
        float e1 = e({1, 2, 1}), e2 = e({3, 2, 2});
        CHECK(s.target.r == doctest::Approx(1000 * e1 * 1));
        CHECK(s.target.g == doctest::Approx((1000 * e1 + 100 * e2) * 2));
        CHECK(s.target.b == doctest::Approx((1000 * e1 + 10 * e2) * 3));
    }
    Goal regions = Goal::parse(R"({"regions": [{"target": 1}]})");
    CHECK_THROWS_AS(ilp::apply_ground_truth(regions, est, sensors), ilp::Error);
}

TEST_CASE("sensors: the default ground-truth region covers the demo apartment's inner surfaces") {
    std::string path = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
    const ilp::Scene scene = ilp::Scene::load(path);  // shipped with the repository: must load
    Goal g = Goal::parse(R"({"type": "ground_truth", "sensors": 2000, "lights": [{"position": [2, 2.3, 2], "flux": 1}]})");
    auto sensors = ilp::sample_sensors(scene, g);
    REQUIRE(sensors.size() == 2000);
    // Every measured side faces the inside of the apartment (x 0..12, z 0..9, y 0..2.6): a point
    // stepped 5 cm along the normal stays inside the footprint.
    size_t outside = 0;
    for (const auto& s : sensors) {
        Vec3 q = s.position + s.normal * 0.05f;
        outside += !(q.x > 0 && q.x < 12 && q.z > 0 && q.z < 9 && q.y > 0 && q.y < 2.6f);
    }
    CHECK(outside == 0);
    Goal floors = Goal::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment-goal.json");
    for (const auto& s : ilp::sample_sensors(scene, floors)) CHECK(s.normal.y == doctest::Approx(1));
}
