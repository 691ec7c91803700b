// The direct estimator against closed-form irradiance: E = Φ cosθ / (4π d²), exact shadows.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/scene.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// A square of half-size h at height y (winding gives +y; the estimator must not care).
void add_square(std::vector<ilp::Vec3>& p, std::vector<ilp::Triangle>& t, float h, float y,
                float cx = 0, float cz = 0) {
    const uint32_t b = static_cast<uint32_t>(p.size());
    p.insert(p.end(), {{cx - h, y, cz - h}, {cx + h, y, cz - h}, {cx + h, y, cz + h}, {cx - h, y, cz + h}});
    t.push_back({{b, b + 2, b + 1}, 0, 0});
    t.push_back({{b, b + 3, b + 2}, 0, 0});
}

ilp::Scene plane_scene(bool with_occluder) {
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    add_square(p, t, 100.0f, 0.0f);
    if (with_occluder) add_square(p, t, 0.5f, 1.0f);
    return ilp::Scene::from_triangles(p, t, {}, {});
}

double analytic(ilp::Vec3 light, const ilp::SensorPoint& s) {
    const double wx = light.x - s.position.x, wy = light.y - s.position.y, wz = light.z - s.position.z;
    const double d2 = wx * wx + wy * wy + wz * wz;
    const double cos = (s.normal.x * wx + s.normal.y * wy + s.normal.z * wz) / std::sqrt(d2);
    return std::max(0.0, cos) / (4.0 * kPi * d2);
}

std::vector<ilp::SensorPoint> floor_grid(int n, float half, float y = 1e-3f) {
    std::vector<ilp::SensorPoint> s;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            s.push_back({{-half + 2 * half * (i + 0.5f) / n, y, -half + 2 * half * (j + 0.5f) / n}, {0, 1, 0}});
    return s;
}

std::vector<float> run(ilp::RadianceEstimator& est, const std::vector<ilp::Vec3>& lights,
                       const std::vector<ilp::SensorPoint>& sensors) {
    est.set_sensors(sensors);
    std::vector<float> out(lights.size() * sensors.size() * 3, -1.0f);
    est.estimate(lights.data(), lights.size(), 0, sensors.size(), out.data(), nullptr);
    return out;
}

}  // namespace

TEST_CASE("direct: a point light above a large plane gives cos/(4 pi d^2)") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(plane_scene(false));
    const std::vector<ilp::Vec3> lights = {{0.3f, 2.0f, -0.4f}, {-7.0f, 0.5f, 3.0f}, {12.0f, 9.0f, 1.0f}};
    const auto sensors = floor_grid(40, 20.0f);  // 1600 sensors, down to grazing angles
    const auto out = run(*est, lights, sensors);
    size_t checked = 0;
    for (size_t l = 0; l < lights.size(); ++l)
        for (size_t s = 0; s < sensors.size(); ++s) {
            const double want = analytic(lights[l], sensors[s]);
            for (int c = 0; c < 3; ++c) {
                const float got = out[(l * sensors.size() + s) * 3 + c];
                REQUIRE(want > 0);
                REQUIRE(std::abs(got - want) <= 1e-4 * want);
                ++checked;
            }
        }
    CHECK(checked == 3 * 1600 * 3);
    // Straight below a light at height 2: 1 / (4 pi 2^2) with the sensor offset taken into account.
    ilp::Vec3 above{0, 2.001f, 0};
    float e[3];
    est->set_sensors({{{0, 0.001f, 0}, {0, 1, 0}}});
    est->estimate(&above, 1, 0, 1, e, nullptr);
    CHECK(e[0] == doctest::Approx(1.0 / (16.0 * kPi)).epsilon(1e-6));
}

TEST_CASE("direct: an occluder casts an exact shadow") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(plane_scene(true));
    // Light at height 2 over a 1 x 1 occluder at height 1: the shadow on the floor is
    // [-1, 1]^2 (scaled by 2 / (2 - 1)), shrunk a hair by the sensor offset.
    const ilp::Vec3 light{0, 2, 0};
    const auto sensors = floor_grid(60, 3.0f);
    const auto out = run(*est, {light}, sensors);
    size_t inside = 0, outside = 0;
    for (size_t s = 0; s < sensors.size(); ++s) {
        const float ax = std::abs(sensors[s].position.x), az = std::abs(sensors[s].position.z);
        const float e = out[3 * s];
        if (ax < 0.98f && az < 0.98f) {
            CHECK(e == 0.0f);
            ++inside;
        } else if (ax > 1.02f || az > 1.02f) {
            const double want = analytic(light, sensors[s]);
            CHECK(std::abs(e - want) <= 1e-4 * want);
            ++outside;
        }
    }
    CHECK(inside > 300);
    CHECK(outside > 2000);
    // The occluder's own top face sees the light unshadowed.
    est->set_sensors({{{0.2f, 1.001f, 0.1f}, {0, 1, 0}}});
    float e[3];
    est->estimate(&light, 1, 0, 1, e, nullptr);
    CHECK(e[0] == doctest::Approx(analytic(light, {{0.2f, 1.001f, 0.1f}, {0, 1, 0}})).epsilon(1e-5));
}

TEST_CASE("direct: the back side of a sensor gets exactly zero") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(plane_scene(false));
    const std::vector<ilp::SensorPoint> sensors = {
        {{0, 0.001f, 0}, {0, -1, 0}},   // above the plane, facing away from the light
        {{0, -0.001f, 0}, {0, -1, 0}},  // under the plane, facing down
        {{0, -0.001f, 0}, {0, 1, 0}},   // under the plane, facing the light through the plane
        {{0, 0.001f, 0}, {1, 0, 0}},    // perpendicular: light exactly in its plane
        {{0, 0.001f, 0}, {0, 1, 0}},    // control: lit
    };
    const auto out = run(*est, {{0, 2.001f, 0}}, sensors);
    for (int c = 0; c < 3; ++c) {
        CHECK(out[0 * 3 + c] == 0.0f);
        CHECK(out[1 * 3 + c] == 0.0f);
        CHECK(out[2 * 3 + c] == 0.0f);
        CHECK(out[3 * 3 + c] == 0.0f);
        CHECK(out[4 * 3 + c] == doctest::Approx(1.0 / (16.0 * kPi)).epsilon(1e-6));
    }
    // A light under the plane does not reach an upward-facing sensor above it.
    const auto below = run(*est, {{0, -2, 0}}, {sensors[4]});
    CHECK(below[0] == 0.0f);
}

TEST_CASE("direct: results do not depend on the thread count") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = plane_scene(true);
    std::vector<ilp::Vec3> lights;
    for (int i = 0; i < 37; ++i) lights.push_back({-2.0f + 0.11f * i, 0.5f + 0.07f * i, 1.0f - 0.05f * i});
    const auto sensors = floor_grid(30, 2.5f);  // 37 x 900 pairs: well above the inline threshold
    std::vector<std::vector<float>> results;
    for (const char* threads : {"1", "2", "7"}) {
        auto est = reg.create("direct", {{"threads", threads}});
        est->set_scene(scene);
        results.push_back(run(*est, lights, sensors));
    }
    CHECK(results[0] == results[1]);
    CHECK(results[0] == results[2]);
    size_t zeros = 0;
    for (float v : results[0]) zeros += v == 0.0f;
    CHECK(zeros > 0);                     // some shadowed ...
    CHECK(zeros < results[0].size() / 2);  // ... most lit
}

TEST_CASE("direct: sub-ranges of sensors and standard errors") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(plane_scene(false));
    const auto sensors = floor_grid(10, 1.0f);
    const std::vector<ilp::Vec3> lights = {{0, 1, 0}, {0.5f, 2, 0.5f}};
    const auto full = run(*est, lights, sensors);
    std::vector<float> part(2 * 30 * 3), err(2 * 30 * 3, -1.0f);
    est->estimate(lights.data(), 2, 40, 70, part.data(), err.data());
    for (size_t l = 0; l < 2; ++l)
        for (size_t s = 0; s < 30; ++s)
            for (int c = 0; c < 3; ++c)
                CHECK(part[(l * 30 + s) * 3 + c] == full[(l * 100 + 40 + s) * 3 + c]);
    for (float e : err) CHECK(e == 0.0f);
    float out[3];
    CHECK_THROWS_AS(est->estimate(lights.data(), 1, 90, 101, out, nullptr), ilp::Error);
    const ilp::Vec3 bad{NAN, 0, 0};
    CHECK_THROWS_WITH_AS(est->estimate(&bad, 1, 0, 1, out, nullptr),
                         doctest::Contains("estimator direct: estimate: light 0 is not finite"), ilp::Error);
}

TEST_CASE("direct: 8- and 16-ray packets give the same visibility, and packet is checked") {
    // The demo flat: walls, doors and furniture, so that most packets mix lit and shadowed rays.
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = ilp::Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    const ilp::Bounds& b = scene.bounds();
    auto at = [&](float u, float v, float w) {
        const ilp::Vec3 e = b.extent();
        return ilp::Vec3{b.lo.x + u * e.x, b.lo.y + v * e.y, b.lo.z + w * e.z};
    };
    std::vector<ilp::Vec3> lights;
    for (int i = 0; i < 23; ++i)
        lights.push_back(at(std::fmod(0.37f * i + 0.05f, 1.0f), 0.2f + 0.6f * std::fmod(0.61f * i, 1.0f),
                            std::fmod(0.53f * i + 0.11f, 1.0f)));
    std::vector<ilp::SensorPoint> sensors;  // 997: not a multiple of 8 or 16, so packets run partly full
    for (int i = 0; i < 997; ++i) {
        const float u = std::fmod(0.618034f * i, 1.0f), w = std::fmod(0.754878f * i, 1.0f);
        const ilp::Vec3 n = i % 3 == 0 ? ilp::Vec3{1, 0, 0} : ilp::Vec3{0, 1, 0};
        sensors.push_back({at(u, 0.01f + 0.3f * float(i % 7) / 7.0f, w), n});
    }
    std::vector<std::vector<float>> results;
    for (const char* lanes : {"8", "16"}) {
        auto est = reg.create("direct", {{"packet", lanes}, {"threads", "2"}});
        est->set_scene(scene);
        results.push_back(run(*est, lights, sensors));
        // A block that starts mid-way: the sub-range's own packets.
        std::vector<float> part(lights.size() * 300 * 3);
        est->estimate(lights.data(), lights.size(), 101, 401, part.data(), nullptr);
        for (size_t l = 0; l < lights.size(); ++l)
            for (size_t s = 0; s < 300; ++s)
                CHECK(part[(l * 300 + s) * 3] == results.back()[(l * sensors.size() + 101 + s) * 3]);
    }
    CHECK(results[0] == results[1]);
    size_t zeros = 0;
    for (float v : results[0]) zeros += v == 0.0f;
    CHECK(zeros > results[0].size() / 10);  // walls shadow many pairs ...
    CHECK(zeros < results[0].size() * 9 / 10);  // ... and many are lit
    CHECK_THROWS_WITH_AS(reg.create("direct", {{"packet", "12"}}), doctest::Contains("packet=12: expected 8 or 16"),
                         ilp::Error);
    CHECK_THROWS_WITH_AS(reg.create("direct", {{"packet", "4"}}), doctest::Contains("packet=4"), ilp::Error);
}
