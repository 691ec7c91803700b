// Pictures: the linear irradiance image against E = Φ cosθ / (4π d²), the goal/error images of
// a perfect design, and the plan view of the demo apartment.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/render.hpp"
#include "ilp/scene.hpp"
#include "unit/test_render_support.hpp"

using namespace ilp_test;

namespace {

ilp::Camera top_camera(int n, float extent) {
    ilp::Camera c;
    c.orthographic = true;
    c.position = {0, 5, 0};
    c.look_at = {0, 0, 0};
    c.up = {0, 0, -1};
    c.ortho_height = extent;
    c.width = c.height = n;
    return c;
}

ilp::Goal ground_truth_floor_goal(const std::vector<ilp::GroundTruthLight>& lights) {
    ilp::Goal g;
    g.kind = ilp::GoalKind::GroundTruth;
    g.unit = "lx";
    ilp::GoalRegion r;
    r.name = "floor";
    r.select.materials = {"floor"};
    r.select.facing = "up";
    g.regions = {r};
    g.lights = lights;
    g.sensor_count = 200;
    return g;
}

}  // namespace

TEST_CASE("render: one light above a floor is brightest below it and falls off as cos/(4 pi d^2)") {
    const ilp::Scene scene = floor_scene();
    ExactDirect est;
    est.set_scene(scene);
    ilp::Renderer renderer(scene);
    const ilp::Camera cam = top_camera(101, 10.0f);
    const ilp::SurfaceBuffer s = renderer.trace(cam);
    const ilp::Vec3 light{0.0f, 2.0f, 0.0f};
    const float flux = 1000.0f;
    const ilp::LinearImage img = ilp::render_irradiance(renderer, s, {{light, ilp::Rgb(flux), -1}}, est);
    CHECK(est.set_sensor_calls == 1);  // one batch for the whole picture

    // Every pixel hits the floor, and the brightest one is the pixel under the light.
    int best_x = -1, best_y = -1;
    float best = -1;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            REQUIRE(img.valid_at(x, y));
            if (img.at(x, y).g > best) best = img.at(x, y).g, best_x = x, best_y = y;
        }
    CHECK(best_x == 50);
    CHECK(best_y == 50);

    // Two distances: straight below (d = 2, cos = 1) and 3 m to the side (d = √13, cos = 2/√13),
    // evaluated where the renderer measures: a hair off the floor, towards the camera.
    auto expected = [&](int x, int y) {
        const size_t i = size_t(y) * 101 + size_t(x);
        const ilp::Vec3 p = s.position[i] + s.normal[i] * renderer.surface_offset();
        const double dx = light.x - p.x, dy = light.y - p.y, dz = light.z - p.z;
        const double d2 = dx * dx + dy * dy + dz * dz;
        return flux * (dy / std::sqrt(d2)) / (4 * kPi * d2);
    };
    CHECK(img.at(50, 50).r == doctest::Approx(expected(50, 50)).epsilon(2e-3));
    CHECK(img.at(50, 50).r == doctest::Approx(1000.0 / (4 * kPi * 4.0)).epsilon(3e-3));
    CHECK(img.at(80, 50).r == doctest::Approx(expected(80, 50)).epsilon(2e-3));
    const ilp::Vec3 side = s.position[50 * 101 + 80];
    CHECK(side.x == doctest::Approx(3.0).epsilon(0.02));  // pixel centre 80.5 of 101 over 10 m
    const double ratio = img.at(80, 50).b / img.at(50, 50).b;
    const double h = 2.0 - renderer.surface_offset(), d1 = std::hypot(double(side.x), h);
    CHECK(ratio == doctest::Approx(std::pow(h / d1, 3.0)).epsilon(1e-3));  // cosθ/d² = h/d³
    // Symmetry: the same distance in four directions gives the same value.
    CHECK(img.at(20, 50).g == doctest::Approx(img.at(80, 50).g).epsilon(1e-4));
    CHECK(img.at(50, 20).g == doctest::Approx(img.at(50, 80).g).epsilon(1e-4));
}

TEST_CASE("render: the flux scales each channel and lights add up") {
    const ilp::Scene scene = floor_scene();
    ExactDirect est;
    est.set_scene(scene);
    ilp::Renderer renderer(scene);
    const ilp::SurfaceBuffer s = renderer.trace(top_camera(41, 10.0f));
    const ilp::Vec3 a{-2, 2, 0}, b{2, 2.5f, 1};
    const ilp::LinearImage one = ilp::render_irradiance(renderer, s, {{a, {100, 200, 300}, -1}}, est);
    const ilp::LinearImage both =
        ilp::render_irradiance(renderer, s, {{a, {100, 200, 300}, -1}, {b, {50, 50, 50}, -1}}, est);
    const ilp::LinearImage other = ilp::render_irradiance(renderer, s, {{b, {50, 50, 50}, -1}}, est);
    for (size_t i = 0; i < s.size(); i += 37) {
        CHECK(one.pixels[i].g == doctest::Approx(2 * one.pixels[i].r).epsilon(1e-5));
        CHECK(one.pixels[i].b == doctest::Approx(3 * one.pixels[i].r).epsilon(1e-5));
        CHECK(both.pixels[i].r == doctest::Approx(one.pixels[i].r + other.pixels[i].r).epsilon(1e-5));
    }
}

TEST_CASE("render: a perspective camera sees the light's spot where the light projects") {
    const ilp::Scene scene = floor_scene();
    ExactDirect est;
    est.set_scene(scene);
    ilp::Renderer renderer(scene);
    ilp::Camera cam;
    cam.position = {0, 6, 8};
    cam.look_at = {0, 0, 0};
    cam.width = 160;
    cam.height = 120;
    const ilp::Vec3 light{1.0f, 1.0f, -1.0f};
    const ilp::SurfaceBuffer s = renderer.trace(cam);
    const ilp::LinearImage img = ilp::render_irradiance(renderer, s, {{light, ilp::Rgb(100), -1}}, est);
    size_t best = 0;
    for (size_t i = 0; i < s.size(); ++i)
        if (img.valid[i] && img.pixels[i].r > img.pixels[best].r) best = i;
    const ilp::ProjectedPoint below = ilp::project(cam, {light.x, 0.0f, light.z});
    CHECK(std::fabs(float(best % 160) + 0.5f - below.x) < 1.5f);
    CHECK(std::fabs(float(best / 160) + 0.5f - below.y) < 1.5f);
    // project() and trace() agree: the pixel under the projection of a floor point hits that point.
    const size_t px = size_t(below.y) * 160 + size_t(below.x);
    CHECK(std::fabs(s.position[px].x - light.x) < 0.1f);
    CHECK(std::fabs(s.position[px].z - light.z) < 0.1f);
}

TEST_CASE("render: the error image of a perfect design is uniformly the zero colour") {
    const ilp::Scene scene = floor_scene(true);
    ExactDirect est;
    est.set_scene(scene);
    const std::vector<ilp::GroundTruthLight> truth = {{{-2, 2.5f, -1}, ilp::Rgb(800)}, {{2, 2.5f, 2}, {600, 500, 400}}};
    const ilp::Goal goal = ground_truth_floor_goal(truth);
    ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    ilp::apply_ground_truth(goal, est, sensors);
    ilp::Renderer renderer(scene);
    const ilp::Camera cam = ilp::auto_camera(scene, 200, 150);
    const ilp::SurfaceBuffer s = renderer.trace(cam);

    std::vector<ilp::Light> perfect;
    for (const auto& t : truth) perfect.push_back({t.position, t.flux, -1});
    const ilp::LinearImage goal_img = ilp::render_goal(renderer, s, goal, &est);
    const ilp::LinearImage result = ilp::render_irradiance(renderer, s, perfect, est);

    ilp::ErrorMapOptions eo;
    eo.legend = false;
    const ilp::Image e = ilp::error_map(s, result, goal_img, eo);
    const ilp::Rgb zero = ilp::error_zero_colour();
    const uint8_t z[3] = {uint8_t(std::lround(zero.r * 255)), uint8_t(std::lround(zero.g * 255)),
                          uint8_t(std::lround(zero.b * 255))};
    size_t goal_pixels = 0, other = 0;
    for (int y = 0; y < e.height; ++y)
        for (int x = 0; x < e.width; ++x) {
            const uint8_t* p = e.at(x, y);
            if (goal_img.valid_at(x, y)) {
                ++goal_pixels;
                REQUIRE(p[0] == z[0]);
                REQUIRE(p[1] == z[1]);
                REQUIRE(p[2] == z[2]);
            } else if (p[0] == z[0] && p[1] == z[1] && p[2] == z[2]) {
                ++other;
            }
        }
    CHECK(goal_pixels > 5000);  // the floor fills a good part of the view
    CHECK(other == 0);          // nothing but the goal is drawn in the zero colour

    // A design 30 % too bright is red on the goal (r > b), 30 % too dark blue.
    std::vector<ilp::Light> bright = perfect, dark = perfect;
    for (auto& l : bright) l.flux = {l.flux.r * 1.3f, l.flux.g * 1.3f, l.flux.b * 1.3f};
    for (auto& l : dark) l.flux = {l.flux.r * 0.7f, l.flux.g * 0.7f, l.flux.b * 0.7f};
    float scale = 0;
    const ilp::Image eb = ilp::error_map(s, ilp::render_irradiance(renderer, s, bright, est), goal_img, eo, &scale);
    const ilp::Image ed = ilp::error_map(s, ilp::render_irradiance(renderer, s, dark, est), goal_img, eo);
    CHECK(scale > 0);
    size_t red = 0, blue = 0;
    for (int y = 0; y < e.height; ++y)
        for (int x = 0; x < e.width; ++x)
            if (goal_img.valid_at(x, y)) {
                red += eb.at(x, y)[0] > eb.at(x, y)[2] + 8;
                blue += ed.at(x, y)[2] > ed.at(x, y)[0] + 8;
            }
    CHECK(red > goal_pixels * 9 / 10);
    CHECK(blue > goal_pixels * 9 / 10);
}

TEST_CASE("render: the goal image shows region targets on the measured side only") {
    const ilp::Scene scene = floor_scene(true);
    ilp::Goal goal;
    goal.unit = "lx";
    ilp::GoalRegion r;
    r.name = "floor";
    r.select.materials = {"floor"};
    r.select.facing = "up";
    r.target = {300, 250, 200};
    goal.regions = {r};
    ilp::Renderer renderer(scene);
    // From above (ceiling cut away) the floor is seen from its measured side ...
    const ilp::Camera above = ilp::plan_camera(scene, 120);
    const ilp::SurfaceBuffer s = renderer.trace(above);
    const ilp::LinearImage g = ilp::render_goal(renderer, s, goal, nullptr);
    const ilp::ProjectedPoint c = ilp::project(above, {0.5f, 0, 0.5f});
    REQUIRE(g.valid_at(int(c.x), int(c.y)));
    CHECK(g.at(int(c.x), int(c.y)).r == 300);
    CHECK(g.at(int(c.x), int(c.y)).b == 200);
    // ... and from below it is not the goal at all.
    ilp::Camera below = above;
    below.cut_height.reset();
    below.position = {0, -5, 0};
    below.look_at = {0, 0, 0};
    const ilp::SurfaceBuffer sb = renderer.trace(below);
    const ilp::LinearImage gb = ilp::render_goal(renderer, sb, goal, nullptr);
    size_t hits = 0, valid = 0;
    for (size_t i = 0; i < sb.size(); ++i) hits += sb.hit(i), valid += gb.valid[i];
    CHECK(hits > 0);
    CHECK(valid == 0);
}

TEST_CASE("render: the plan view of the demo apartment shows every room's floor, not its ceiling") {
    const std::string path = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
    if (!std::filesystem::exists(path)) {
        MESSAGE("demo/apartment.obj is absent: skipping the apartment plan test");
        return;
    }
    const ilp::Scene scene = ilp::Scene::load(path);
    const ilp::Goal truth = ilp::Goal::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment-ground-truth.json");
    ExactDirect est;
    est.set_scene(scene);
    ilp::Renderer renderer(scene);
    const ilp::Camera plan = ilp::plan_camera(scene, 480);
    CHECK(plan.height == doctest::Approx(480 * 9.0 / 12.0).epsilon(0.02));
    const ilp::SurfaceBuffer s = renderer.trace(plan);
    std::vector<ilp::Light> lights;
    for (const auto& l : truth.lights) lights.push_back({l.position, l.flux, -1});
    const ilp::LinearImage lin = ilp::render_irradiance(renderer, s, lights, est);
    ilp::ToneMapOptions tm;
    tm.white = 40;  // lx: the known lights give 8–22 lx on the floors
    tm.shade_by_albedo = true;
    const ilp::Image img = ilp::tone_map(scene, s, lin, tm);

    // A free spot of floor in each room (the room centre, moved off the bed and the bathtub).
    struct Spot {
        const char* room;
        float x, z;
    };
    const Spot spots[] = {{"living", 3.8f, 2.2f},  {"kitchen", 9.7f, 2.2f}, {"corridor", 6.0f, 4.9f},
                          {"bedroom", 3.1f, 6.4f}, {"study", 6.5f, 7.2f},   {"bath", 9.6f, 6.5f}};
    const int floor_material = scene.find_material("floor");
    REQUIRE(floor_material >= 0);
    for (const Spot& sp : spots) {
        CAPTURE(sp.room);
        const ilp::ProjectedPoint p = ilp::project(plan, {sp.x, 0.0f, sp.z});
        const int x = int(p.x), y = int(p.y);
        REQUIRE(x >= 0);
        REQUIRE(y >= 0);
        REQUIRE(x < plan.width);
        REQUIRE(y < plan.height);
        const size_t i = size_t(y) * size_t(plan.width) + size_t(x);
        REQUIRE(s.hit(i));
        const ilp::Triangle& t = scene.triangles()[size_t(s.triangle[i])];
        CHECK(int(t.material) == floor_material);
        CHECK(scene.groups()[t.group] == std::string("floor_") + sp.room);
        CHECK(s.position[i].y == doctest::Approx(0.0).epsilon(1e-3));
        // Wood-coloured (albedo 0.60 0.45 0.30) and lit, not ceiling grey or black.
        const uint8_t* c = img.at(x, y);
        CHECK(int(c[0]) > int(c[2]) + 15);
        CHECK(int(c[0]) > 40);
    }
}

TEST_CASE("render: cameras parse and reject malformed text") {
    const ilp::Scene scene = floor_scene();
    const ilp::Camera c = ilp::parse_camera("1,2,3, 0,0,0,45", scene, 64, 48);
    CHECK(c.position.y == 2.0f);
    CHECK(c.fov_deg == 45.0f);
    CHECK_THROWS_AS(ilp::parse_camera("1,2,3,0,0,0", scene, 64, 48), ilp::Error);
    CHECK_THROWS_AS(ilp::parse_camera("1,2,x,0,0,0,45", scene, 64, 48), ilp::Error);
    CHECK_THROWS_AS(ilp::parse_camera("1,2,3,0,0,0,200", scene, 64, 48), ilp::Error);
    CHECK_THROWS_AS(ilp::parse_camera("1,1,1,1,1,1,45", scene, 64, 48), ilp::Error);
    CHECK_THROWS_AS(ilp::parse_camera("1,2,3,0,0,0,45", scene, 0, 48), ilp::Error);
    try {
        ilp::parse_camera("1,2,x,0,0,0,45", scene, 64, 48, "--camera");
    } catch (const ilp::Error& e) {
        CHECK(std::string(e.what()).find("field 3") != std::string::npos);
    }
}

TEST_CASE("render: PNG round trip keeps every pixel") {
    ilp::Image img(7, 5, {0.2f, 0.4f, 0.6f});
    img.set(3, 2, 255, 0, 10);
    const std::string dir = (std::filesystem::temp_directory_path() / "ilp_render_png_test").string();
    std::filesystem::create_directories(dir);
    ilp::write_png(dir + "/a.png", img);
    const ilp::Image back = ilp::decode_png(dir + "/a.png");
    CHECK(back.width == 7);
    CHECK(back.height == 5);
    CHECK(back.rgb == img.rgb);
    CHECK_THROWS_AS(ilp::decode_png(dir + "/missing.png"), ilp::Error);
    std::filesystem::remove_all(dir);
}
