// Candidate lights: the grid, its filters (in their order), mounting, and admissible().
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "candidates/sensor_visibility.hpp"
#include "random/random.hpp"
#include "geometry/ray_scene.hpp"
#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"
#include "unit/test_distance.hpp"
#include "unit/test_goal_builder.inc"

using ilp::Vec3;

namespace {

using ilp_test::scene_distance;

// The 4 x 2.5 x 3 room with a closed, floating solid cube (1..2, 0.3..1.3, 1..2), so the floor
// sensors under it are outside it.
ilp::Scene furnished_room() {
    ilp_test_goal::Builder b;
    b.box({0, 0, 0}, {4, 2.5f, 3}, true, "room");
    b.box({1, 0.3f, 1}, {2, 1.3f, 2}, false, "cube", false, "furniture", "furniture", "furniture");
    return b.scene("room.obj");
}

ilp::SensorSet floor_sensors(const ilp::Scene& s, int n = 300) {
    ilp::Goal g = ilp::Goal::parse("{\"sensors\": " + std::to_string(n) +
                                   ", \"regions\": [{\"group\": \"floor_room\", \"facing\": \"up\", \"target\": 100}]}");
    return ilp::sample_sensors(s, g);
}

bool inside_cube(Vec3 p) { return p.x > 1 && p.x < 2 && p.y > 0.3f && p.y < 1.3f && p.z > 1 && p.z < 2; }
bool inside_room(Vec3 p) { return p.x > 0 && p.x < 4 && p.y > 0 && p.y < 2.5f && p.z > 0 && p.z < 3; }

ilp::CandidateOptions grid_options() {
    ilp::CandidateOptions o;
    o.cell_size = 0.2f;
    ilp::Bounds box;
    box.lo = {-1, -1, -1};
    box.hi = {5, 3.4f, 4};  // larger than the room: the outside must be filtered away
    o.box = box;
    return o;
}

}  // namespace

TEST_CASE("candidates: ray scene queries") {
    ilp::Scene s = furnished_room();
    ilp::geometry::RayScene rays(s);
    // distances from the room centre line: floor 0, ceiling 2.5, cube top 1.3
    auto hit = rays.intersect({3, 2, 1.5f}, {0, -1, 0});
    REQUIRE(hit.has_value());
    CHECK(hit->distance == doctest::Approx(2.0));
    CHECK(s.groups()[s.triangles()[hit->triangle].group] == "floor_room");
    hit = rays.intersect({1.5f, 2, 1.5f}, {0, -1, 0});
    REQUIRE(hit.has_value());
    CHECK(hit->distance == doctest::Approx(0.7));
    CHECK(rays.occluded({1.5f, 2, 1.5f}, {1.5f, 0.01f, 1.5f}, 1e-4f));
    CHECK_FALSE(rays.occluded({3, 2, 1.5f}, {3, 0.01f, 1.5f}, 1e-4f));
    CHECK_FALSE(rays.intersect({3, 2, 1.5f}, {0, -1, 0}, 0, 1.5f).has_value());
    // closest surface: matches the brute-force reference
    for (Vec3 p : {Vec3(3, 1.2f, 1.5f), Vec3(0.3f, 2.4f, 0.2f), Vec3(1.5f, 0.8f, 1.5f), Vec3(2.3f, 1.4f, 2.2f)}) {
        auto c = rays.closest(p);
        REQUIRE(c.has_value());
        CHECK(c->distance == doctest::Approx(scene_distance(s, p)).epsilon(1e-4));
        CHECK(length(c->point - p) == doctest::Approx(c->distance).epsilon(1e-4));
        CHECK(rays.within(p, c->distance * 1.01f));
        CHECK_FALSE(rays.within(p, c->distance * 0.99f));
    }
    CHECK_FALSE(rays.closest({3, 1.2f, 1.5f}, 0.1f).has_value());
    // a subset scene reports indices into the full scene
    std::vector<uint32_t> ceiling;
    for (uint32_t t = 0; t < s.triangle_count(); ++t)
        if (s.groups()[s.triangles()[t].group] == "ceiling_room") ceiling.push_back(t);
    ilp::geometry::RayScene only(s, ceiling);
    auto up = only.intersect({3, 0.5f, 1.5f}, {0, 1, 0});
    REQUIRE(up.has_value());
    CHECK(up->distance == doctest::Approx(2.0));
    CHECK(s.groups()[s.triangles()[up->triangle].group] == "ceiling_room");
    CHECK(only.closest({3, 0.5f, 1.5f})->distance == doctest::Approx(2.0));
}

TEST_CASE("candidates: the filters keep free, visible cells away from the goal") {
    ilp::Scene s = furnished_room();
    ilp::SensorSet sensors = floor_sensors(s);
    ilp::CandidateOptions o = grid_options();
    ilp::CandidateSet c = ilp::CandidateSet::build(s, sensors, o);

    const auto& r = c.report();
    REQUIRE(r.size() == 6);
    CHECK(r[0].filter == "grid");
    CHECK(r[1].filter == "free space");
    CHECK(r[2].filter == "admissible air");
    CHECK(r[3].filter == "away from goal");
    CHECK(r[4].filter == "sees a sensor");
    CHECK(r[5].filter == "admissible");
    CHECK(r[5].remaining == r[4].remaining);  // the final check agrees with the filters
    CHECK(r[0].remaining == 30 * 22 * 25);  // 6 x 4.4 x 5 at 0.2
    for (size_t i = 1; i < r.size(); ++i) CHECK(r[i].remaining <= r[i - 1].remaining);
    CHECK(r.back().remaining == c.size());
    CHECK(c.cell_size() == doctest::Approx(0.2));
    REQUIRE(c.size() > 100);

    for (Vec3 p : c.positions()) {
        CHECK(scene_distance(s, p) >= o.min_distance_geometry);
        float nearest = std::numeric_limits<float>::infinity();
        for (const auto& x : sensors) nearest = std::min(nearest, length(x.position - p));
        CHECK(nearest >= o.min_distance_goal);
        CHECK_FALSE(inside_cube(p));
        CHECK(inside_room(p));  // the room is closed: nothing outside sees a sensor
    }
    // The room's free air at >= 0.5 m above the floor minus the cube region is large; a fair
    // share of the in-room cells must survive (the filters are not over-eager).
    size_t room_cells = 0;
    for (int k = 0; k < 25; ++k)
        for (int j = 0; j < 22; ++j)
            for (int i = 0; i < 30; ++i) {
                Vec3 p{-1 + (i + 0.5f) * 0.2f, -1 + (j + 0.5f) * 0.2f, -1 + (k + 0.5f) * 0.2f};
                room_cells += inside_room(p) && p.y > 0.55f && p.y < 2.45f && !inside_cube(p) ? 1 : 0;
            }
    CHECK(c.size() > room_cells * 8 / 10);

    // deterministic
    ilp::CandidateSet again = ilp::CandidateSet::build(s, sensors, o);
    CHECK(again.positions() == c.positions());
}

namespace {

// The cached walk against the plain "every facing sensor by Embree" filter, point by point, in
// grid order (how build() walks) and shuffled (caches holding far-away blockers), and with one
// walk per chunk of 256 like build(). Returns how many points see a sensor.
size_t check_visibility_matches_brute_force(const ilp::Scene& s, const ilp::SensorSet& sensors, Vec3 lo, Vec3 hi,
                                            float cell) {
    ilp::geometry::RayScene rays(s);
    ilp::candidates::SensorVisibility sees(s, rays, sensors);
    std::vector<Vec3> pts;
    for (float z = lo.z; z < hi.z; z += cell)
        for (float y = lo.y; y < hi.y; y += cell)
            for (float x = lo.x; x < hi.x; x += cell) pts.push_back({x, y, z});
    std::vector<uint8_t> brute(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) brute[i] = sees.sees_any_brute_force(pts[i], i);
    size_t mismatches = 0;
    for (size_t chunk : {size_t(256), pts.size()}) {
        for (size_t lo_i = 0; lo_i < pts.size(); lo_i += chunk) {
            ilp::candidates::SensorVisibility::Walk walk(sensors.size());
            for (size_t i = lo_i; i < std::min(pts.size(), lo_i + chunk); ++i)
                mismatches += sees.sees_any(pts[i], walk) != (brute[i] != 0);
        }
    }
    std::vector<size_t> perm(pts.size());
    for (size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    ilp::random::Random rng(3);
    for (size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.below(i)]);
    ilp::candidates::SensorVisibility::Walk walk(sensors.size());
    for (size_t i : perm) mismatches += sees.sees_any(pts[i], walk) != (brute[i] != 0);
    CHECK(mismatches == 0);
    return size_t(std::count(brute.begin(), brute.end(), uint8_t(1)));
}

}  // namespace

TEST_CASE("candidates: the cached sees-a-sensor walk answers exactly as tracing every sensor") {
    // Closed room with a floating cube: the outside and the cube's inside see nothing.
    {
        ilp::Scene s = furnished_room();
        ilp::SensorSet sensors = floor_sensors(s);
        size_t seen = check_visibility_matches_brute_force(s, sensors, {-1, -1, -1}, {5, 3.4f, 4}, 0.2f);
        CHECK(seen > 500);
    }
    // A room whose front wall has a window: outside cells in front of it see some sensors,
    // their neighbours none, so cached blockers meet segments that pass the window's edges.
    {
        ilp_test_goal::Builder b;
        const float W = 4, H = 2.5f, D = 3;
        b.quad({0, 0, 0}, {W, 0, 0}, {W, 0, D}, {0, 0, D}, "floor", "floor_room");
        b.quad({0, H, 0}, {0, H, D}, {W, H, D}, {W, H, 0}, "ceiling", "ceiling_room");
        b.quad({0, 0, 0}, {0, 0, D}, {0, H, D}, {0, H, 0}, "wall", "wall_room");
        b.quad({W, 0, 0}, {W, H, 0}, {W, H, D}, {W, 0, D}, "wall", "wall_room");
        b.quad({0, 0, 0}, {0, H, 0}, {W, H, 0}, {W, 0, 0}, "wall", "wall_room");
        // z = D wall around a window x 1.5..2.5, y 1..2
        b.quad({0, 0, D}, {1.5f, 0, D}, {1.5f, H, D}, {0, H, D}, "wall", "wall_room");
        b.quad({2.5f, 0, D}, {W, 0, D}, {W, H, D}, {2.5f, H, D}, "wall", "wall_room");
        b.quad({1.5f, 0, D}, {2.5f, 0, D}, {2.5f, 1, D}, {1.5f, 1, D}, "wall", "wall_room");
        b.quad({1.5f, 2, D}, {2.5f, 2, D}, {2.5f, H, D}, {1.5f, H, D}, "wall", "wall_room");
        ilp::Scene s = b.scene("window.obj");
        ilp::SensorSet sensors = floor_sensors(s, 200);
        size_t seen = check_visibility_matches_brute_force(s, sensors, {-1, -0.5f, -1}, {5, 3, 6}, 0.16f);
        CHECK(seen > 500);
    }
}

TEST_CASE("candidates: the cached sees-a-sensor walk matches on the demo apartment") {
    // The demo ships with the repository: failing to load it is a failure, not a skip.
    const ilp::Scene scene = ilp::Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    ilp::Goal goal = ilp::Goal::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment-goal.json");
    goal.sensor_count = 200;
    ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    const ilp::Bounds& b = scene.bounds();
    check_visibility_matches_brute_force(scene, sensors, b.lo - Vec3(0.5f, 0.5f, 0.5f), b.hi + Vec3(0.5f, 0.5f, 0.5f), 0.3f);
}

TEST_CASE("candidates: a candidate inside a closed box is removed, even without a domain box") {
    ilp::Scene s = furnished_room();
    ilp::SensorSet sensors = floor_sensors(s);
    ilp::CandidateOptions o;
    o.cell_size = 0.1f;
    o.min_distance_goal = 0.2f;
    ilp::CandidateSet c = ilp::CandidateSet::build(s, sensors, o);
    size_t in_cube = 0;
    for (Vec3 p : c.positions()) in_cube += inside_cube(p);
    CHECK(in_cube == 0);
    // ... the admissible space alone removes it, without the visibility filter ...
    o.require_visible = false;
    ilp::CandidateSet air = ilp::CandidateSet::build(s, sensors, o);
    in_cube = 0;
    for (Vec3 p : air.positions()) in_cube += inside_cube(p);
    CHECK(in_cube == 0);
    CHECK_FALSE(air.admissible({1.5f, 0.8f, 1.5f}));
    // ... while with neither, the cube's interior cells are kept
    o.admissible_air = false;
    ilp::CandidateSet all = ilp::CandidateSet::build(s, sensors, o);
    in_cube = 0;
    for (Vec3 p : all.positions()) in_cube += inside_cube(p);
    CHECK(in_cube > 300);  // 0.9^3 m^3 of cells 0.1 m apart at >= 0.05 m from the faces
    CHECK(all.report().back().filter == "away from goal");
}

TEST_CASE("candidates: near geometry keeps only cells within the distance") {
    ilp::Scene s = furnished_room();
    ilp::SensorSet sensors = floor_sensors(s);
    ilp::CandidateOptions o = grid_options();
    o.near_geometry = 0.3f;
    ilp::CandidateSet c = ilp::CandidateSet::build(s, sensors, o);
    REQUIRE(c.report().size() == 7);
    CHECK(c.report()[4].filter == "near geometry");
    ilp::CandidateSet free = ilp::CandidateSet::build(s, sensors, grid_options());
    CHECK(c.size() < free.size());
    CHECK(c.size() > 50);
    for (Vec3 p : c.positions()) {
        float d = scene_distance(s, p);
        CHECK(d <= 0.3f + 1e-5f);
        CHECK(d >= 0.05f);
    }
    // every free candidate within 0.3 of a surface is kept
    size_t expected = 0;
    for (Vec3 p : free.positions()) expected += scene_distance(s, p) <= 0.3f;
    CHECK(c.size() == expected);
    CHECK(c.admissible(c.positions()[0]));
    CHECK_FALSE(c.admissible({3, 1.4f, 1.5f}));  // 1.1 m from every surface
}

TEST_CASE("candidates: mounting puts candidates just below the ceiling") {
    ilp::Scene s = furnished_room();
    ilp::SensorSet sensors = floor_sensors(s);
    ilp::CandidateOptions o;
    o.cell_size = 0.25f;
    ilp::Selector ceiling;
    ceiling.groups = {"ceiling_room"};
    ceiling.facing = "down";
    o.mounting = ceiling;
    o.mounting_offset = 0.05f;
    ilp::CandidateSet c = ilp::CandidateSet::build(s, sensors, o);
    CHECK(c.report().front().filter == "mounting");
    CHECK(c.report().front().remaining == 192);  // 12 m^2 / 0.25^2
    CHECK(c.report().back().filter == "admissible");
    REQUIRE(c.size() > 150);
    for (Vec3 p : c.positions()) {
        CHECK(p.y == doctest::Approx(2.45));
        CHECK(inside_room(p));
    }
    CHECK(c.admissible({2, 2.45f, 1.5f}));
    CHECK(c.admissible({2.1f, 2.4505f, 1.45f}));    // on the mount within 2 % of the offset
    CHECK_FALSE(c.admissible({2.1f, 2.42f, 1.45f}));  // 3 cm off the mount's offset
    CHECK_FALSE(c.admissible({2, 1.2f, 1.5f}));   // far from the ceiling
    CHECK_FALSE(c.admissible({2, 2.55f, 1.5f}));  // above the ceiling, outside the room
    CHECK_FALSE(c.admissible({2, 2.49f, 1.5f}));  // touching it

    // The ceiling's auto side (no facing) is found by rays, with the same result.
    ceiling.facing.clear();
    o.mounting = ceiling;
    ilp::CandidateSet a = ilp::CandidateSet::build(s, sensors, o);
    for (Vec3 p : a.positions()) CHECK(p.y == doctest::Approx(2.45));
}

TEST_CASE("candidates: admissible rejects solids and walls, accepts free cells") {
    ilp::Scene s = furnished_room();
    ilp::SensorSet sensors = floor_sensors(s);
    ilp::CandidateSet c = ilp::CandidateSet::build(s, sensors, grid_options());
    for (size_t i = 0; i < c.size(); i += 97) CHECK(c.admissible(c.positions()[i]));
    CHECK(c.admissible({3.05f, 1.61f, 0.77f}));      // free air, off the cell centres
    CHECK_FALSE(c.admissible({3.5f, 0.3f, 2.5f}));   // free air, but nearer the goal than min_distance_goal
    CHECK_FALSE(c.admissible({1.5f, 0.8f, 1.5f}));   // inside the solid cube
    CHECK_FALSE(c.admissible({1.08f, 0.4f, 1.9f}));  // inside it, near a corner
    CHECK_FALSE(c.admissible({3, 1.2f, 0.02f}));     // within min_distance_geometry of a wall
    CHECK_FALSE(c.admissible({3, 1.2f, -0.3f}));     // outside the room (in the domain box)
    CHECK_FALSE(c.admissible({3, 1.2f, 10}));        // outside the domain
    CHECK_FALSE(c.admissible({NAN, 1, 1}));

    ilp::Bounds box;
    box.lo = {0, 0, 0};
    box.hi = {1, 1, 1};
    ilp::CandidateSet e = ilp::CandidateSet::from_positions({{0.5f, 0.5f, 0.5f}}, box);
    CHECK(e.size() == 1);
    CHECK(e.admissible({0.9f, 0.1f, 0.0f}));
    CHECK_FALSE(e.admissible({1.1f, 0.5f, 0.5f}));
}

TEST_CASE("candidates: nothing left names the filter and the option to relax") {
    ilp::Scene s = furnished_room();
    ilp::SensorSet sensors = floor_sensors(s);
    auto error_of = [&](const ilp::SensorSet& ss, const ilp::CandidateOptions& o) -> std::string {
        try {
            ilp::CandidateSet::build(s, ss, o);
        } catch (const ilp::Error& e) {
            return e.what();
        }
        return "";
    };
    ilp::CandidateOptions o = grid_options();
    o.min_distance_goal = 50;
    std::string e = error_of(sensors, o);
    CHECK(e.find("room.obj") != std::string::npos);
    CHECK(e.find("\"away from goal\"") != std::string::npos);
    CHECK(e.find("min_distance_goal") != std::string::npos);

    o = grid_options();
    o.min_distance_geometry = 3;
    e = error_of(sensors, o);
    CHECK(e.find("\"free space\"") != std::string::npos);
    CHECK(e.find("min_distance_geometry") != std::string::npos);

    // sensors measuring the underside of the floor see nothing inside the room
    ilp::SensorSet down = sensors;
    for (auto& x : down) {
        x.normal = -x.normal;
        x.position.y = -x.position.y;
    }
    // (nor does the room's air count as theirs: they face the outside)
    e = error_of(down, ilp::CandidateOptions{});  // domain = the room (a larger box would see them)
    CHECK(e.find("\"admissible air\"") != std::string::npos);
    CHECK(e.find("--box") != std::string::npos);
    ilp::CandidateOptions old_rule;
    old_rule.admissible_air = false;
    e = error_of(down, old_rule);
    CHECK(e.find("\"sees a sensor\"") != std::string::npos);
    CHECK(e.find("require_visible") != std::string::npos);

    o = grid_options();
    o.min_distance_goal = 0;
    o.near_geometry = 0.01f;
    e = error_of(sensors, o);
    CHECK(e.find("\"near geometry\"") != std::string::npos);
}

TEST_CASE("candidates: demo apartment, grid and ceiling mounting") {
    // The demo ships with the repository: failing to load it is a failure, not a skip.
    const ilp::Scene scene = ilp::Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    ilp::Goal goal = ilp::Goal::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment-goal.json");
    ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    ilp::CandidateOptions o;
    o.cell_size = 0.25f;
    ilp::CandidateSet c = ilp::CandidateSet::build(scene, sensors, o);
    REQUIRE(c.size() > 1000);
    ilp::geometry::RayScene rays(scene);
    for (Vec3 p : c.positions()) {
        CHECK(p.y > 0.05f);
        CHECK(p.y < 2.55f);
        // not inside a 0.1 m wall slab: the closest surface is at least min_distance_geometry away
        CHECK(rays.closest(p)->distance >= o.min_distance_geometry);
        // inside the footprint
        CHECK((p.x > 0.1f && p.x < 11.9f && p.z > 0.1f && p.z < 8.9f));
    }
    ilp::Selector ceilings;
    ceilings.materials = {"ceiling"};
    ceilings.facing = "down";
    o.mounting = ceilings;
    ilp::CandidateSet m = ilp::CandidateSet::build(scene, sensors, o);
    REQUIRE(m.size() > 500);
    for (Vec3 p : m.positions()) CHECK(p.y == doctest::Approx(2.55));
}

TEST_CASE("candidates: build_admissible reaches the wanted count after filtering on the demo") {
    // What `ilp solve --candidates N` and bench_table do: N admissible candidates, not N cells.
    const ilp::Scene scene = ilp::Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    ilp::Goal goal = ilp::Goal::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment-goal.json");
    goal.sensor_count = 200;
    const ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    const size_t wanted = 3000;
    // Free-space grid: the filters (walls, furniture, the goal's clearance) remove most cells.
    ilp::CandidateOptions o;
    o.target_count = wanted;
    const ilp::CandidateSet plain = ilp::CandidateSet::build(scene, sensors, o);
    MESSAGE("free grid: " << wanted << " cells leave " << plain.size());
    CHECK(double(plain.size()) < 0.9 * double(wanted));  // the rule has something to do
    const ilp::CandidateSet grown = ilp::CandidateSet::build_admissible(scene, sensors, o, wanted);
    MESSAGE("build_admissible(" << wanted << "): " << grown.size() << " candidates, cell " << grown.cell_size());
    CHECK(std::fabs(double(grown.size()) - double(wanted)) <= 0.05 * double(wanted));
    CHECK(grown.cell_size() < plain.cell_size());
    for (Vec3 p : grown.positions()) CHECK(grown.admissible(p));
    // Ceiling-mounted (the demo goal's placement): the count grows slower than the cell count.
    const ilp::CandidateOptions mounted = ilp::apply_placement(ilp::CandidateOptions{}, goal.placement);
    REQUIRE(mounted.mounting);
    const ilp::CandidateSet m = ilp::CandidateSet::build_admissible(scene, sensors, mounted, wanted);
    MESSAGE("mounted build_admissible(" << wanted << "): " << m.size() << " candidates");
    CHECK(std::fabs(double(m.size()) - double(wanted)) <= 0.05 * double(wanted));
    // An explicit cell size is kept as given.
    o.cell_size = 0.5f;
    CHECK(ilp::CandidateSet::build_admissible(scene, sensors, o, wanted).size() ==
          ilp::CandidateSet::build(scene, sensors, o).size());
    CHECK_THROWS_AS(ilp::CandidateSet::build_admissible(scene, sensors, ilp::CandidateOptions{}, 0), ilp::Error);
    // A count the largest grid allowed cannot reach is refused, saying what it reached.
    CHECK_THROWS_WITH_AS(ilp::CandidateSet::build_admissible(scene, sensors, ilp::CandidateOptions{}, wanted, 2000),
                         doctest::Contains("3000 admissible candidates cannot be reached: a grid of 3000 cells leaves"),
                         ilp::Error);
}
