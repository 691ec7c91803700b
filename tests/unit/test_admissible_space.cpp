// The admissible space, reachable sensors, the bound, and the invariant that every light of every
// method's design is admissible, on a furnished flat modelled as real interiors are: one floor
// running under the furniture, furniture as boxes without bottoms standing on it (with mixed
// winding), a wall slab between two rooms with a door opening.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ilp/admissible_space.hpp"
#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/reachability.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "unit/test_goal_builder.inc"

using ilp::Vec3;

namespace {

// A box without its bottom face, standing on the floor; `flip` reverses some faces' winding.
void open_box(ilp_test_goal::Builder& b, Vec3 lo, Vec3 hi, const std::string& group, bool flip) {
    Vec3 c[8];
    for (int i = 0; i < 8; ++i) c[i] = {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    b.quad(c[2], c[3], c[7], c[6], "furniture", group, !flip);  // top
    b.quad(c[0], c[1], c[3], c[2], "furniture", group, true);   // z = lo
    b.quad(c[4], c[6], c[7], c[5], "furniture", group, flip);   // z = hi
    b.quad(c[0], c[2], c[6], c[4], "furniture", group, true);   // x = lo
    b.quad(c[1], c[5], c[7], c[3], "furniture", group, !flip);  // x = hi
}

// Two rooms (x 0..4 and 4.1..7, z 0..3, ceiling 2.5) parted by a 0.1 m wall slab with a door
// (z 1..2, up to 2.1); a sofa (x 1..2.5, z 0.2..1, 0.8 high) and a counter (x 5..6.8,
// z 2.4..3, 0.9 high) stand on the one floor quad that runs under them and under the slab.
ilp::Scene furnished_flat() {
    ilp_test_goal::Builder b;
    b.box({0, 0, 0}, {7, 2.5f, 3}, true, "flat");
    b.box({4, 0, 0}, {4.1f, 2.5f, 1}, false, "slab_a", false, "wall", "wall", "wall");
    b.box({4, 0, 2}, {4.1f, 2.5f, 3}, false, "slab_b", false, "wall", "wall", "wall");
    b.box({4, 2.1f, 1}, {4.1f, 2.5f, 2}, false, "lintel", false, "wall", "wall", "wall");
    open_box(b, {1, 0, 0.2f}, {2.5f, 0.8f, 1}, "sofa", false);
    open_box(b, {5, 0, 2.4f}, {6.8f, 0.9f, 3}, "counter", true);
    return b.scene("flat.obj");
}

bool in_box(Vec3 p, Vec3 lo, Vec3 hi) {
    return p.x > lo.x && p.y > lo.y && p.z > lo.z && p.x < hi.x && p.y < hi.y && p.z < hi.z;
}
bool in_sofa(Vec3 p) { return in_box(p, {1, 0, 0.2f}, {2.5f, 0.8f, 1}); }
bool in_counter(Vec3 p) { return in_box(p, {5, 0, 2.4f}, {6.8f, 0.9f, 3}); }
bool in_slab(Vec3 p) { return p.x > 4 && p.x < 4.1f && !(p.z > 1 && p.z < 2 && p.y < 2.1f); }
bool in_flat(Vec3 p) { return in_box(p, {0, 0, 0}, {7, 2.5f, 3}); }

ilp::Goal floor_goal(int sensors, const std::string& placement = "") {
    return ilp::Goal::parse("{\"unit\": \"lx\", \"sensors\": " + std::to_string(sensors) +
                            (placement.empty() ? "" : ", \"placement\": " + placement) +
                            ", \"regions\": [{\"name\": \"floor\", \"group\": \"floor_flat\", \"facing\": \"up\", "
                            "\"target\": 300}]}");
}

}  // namespace

TEST_CASE("admissible space: room air in, furniture cavities, wall slab and outside out") {
    const ilp::Scene s = furnished_flat();
    const ilp::SensorSet seeds = ilp::sample_sensors(s, floor_goal(400));
    const ilp::AdmissibleSpace space = ilp::AdmissibleSpace::build(s, seeds);
    REQUIRE(space.valid());
    CHECK(space.voxel_size() < 0.05f);  // finer than the slab, the door and the candidate grid
    CHECK(space.contains({3, 1.5f, 1.5f}));       // room A
    CHECK(space.contains({6, 2.0f, 1.0f}));       // room B
    CHECK(space.contains({4.05f, 1.0f, 1.5f}));   // the door opening
    CHECK(space.contains({1.75f, 1.2f, 0.6f}));   // above the sofa
    CHECK(space.contains({3, 2.45f, 1.5f}));      // 5 cm under the ceiling (a voxel the ceiling touches)
    CHECK_FALSE(space.contains({1.75f, 0.4f, 0.6f}));   // inside the sofa
    CHECK_FALSE(space.contains({1.05f, 0.75f, 0.25f})); // inside it, in a corner
    CHECK_FALSE(space.contains({5.9f, 0.45f, 2.7f}));   // inside the counter
    CHECK_FALSE(space.contains({4.05f, 1.2f, 0.5f}));   // inside the wall slab
    CHECK_FALSE(space.contains({4.05f, 2.3f, 1.5f}));   // inside the lintel
    CHECK_FALSE(space.contains({3, 2.55f, 1.5f}));      // above the ceiling, outside the flat
    CHECK_FALSE(space.contains({-1, 1, 1}));            // beyond the scene
    CHECK_FALSE(space.contains({NAN, 1, 1}));
    // The sensors face the flat's air (admissible) and the cavities under the sofa, the counter
    // and the slab (not).
    size_t admissible = 0, cavities = 0, faced = 0;
    for (const ilp::AirComponent& c : space.components()) {
        faced += c.sensors;
        (c.admissible ? admissible : cavities) += 1;
    }
    CHECK(admissible == 1);
    CHECK(cavities == 4);  // sofa, counter, the two slab pieces beside the door
    CHECK(faced == seeds.size());
    CHECK(space.components().front().admissible);  // the largest
    // The flat's air less the solids; the voxels that surfaces touch (about 1.5 voxels deep over
    // 90 m^2 of surface) are not counted.
    CHECK(space.admissible_volume() ==
          doctest::Approx(7 * 2.5 * 3 - 0.1 * 2.5 * 3 + 0.1 * 2.1 - 1.2 * 0.8 - 1.08 * 0.9).epsilon(0.1));
    ilp::Bounds sofa{{1.1f, 0.1f, 0.3f}, {2.4f, 0.7f, 0.9f}};
    CHECK_FALSE(space.any_admissible_in(sofa));
}

TEST_CASE("reachable sensors: points under furniture are redrawn, the share is reported") {
    const ilp::Scene s = furnished_flat();
    const ilp::Goal goal = floor_goal(600);
    const ilp::ReachableSensors r = ilp::sample_reachable_sensors(s, goal, ilp::CandidateOptions{});
    CHECK(r.sensors.size() == 600);
    for (const ilp::Sensor& x : r.sensors) {
        CHECK_FALSE(in_sofa(x.position + Vec3(0, 0.01f, 0)));
        CHECK_FALSE(in_counter(x.position + Vec3(0, 0.01f, 0)));
        CHECK_FALSE(in_slab(x.position + Vec3(0, 0.01f, 0)));
    }
    REQUIRE(r.sampling.regions.size() == 1);
    // Sofa 1.2 m^2 + counter 1.08 m^2 + under the slab 0.2 m^2 of a 21 m^2 floor: 11.8 %.
    CHECK(r.sampling.regions[0].unreachable_fraction() == doctest::Approx(2.48 / 21).epsilon(0.2));
    CHECK(r.sampling.regions[0].sensors == 600);

    // Kept on request: the plain sampling, with the unreachable ones counted.
    const ilp::ReachableSensors k = ilp::sample_reachable_sensors(s, goal, ilp::CandidateOptions{}, true);
    const ilp::SensorSet plain = ilp::sample_sensors(s, goal);
    REQUIRE(k.sensors.size() == plain.size());
    for (size_t i = 0; i < plain.size(); ++i) CHECK(k.sensors[i].position == plain[i].position);
    size_t under = 0;
    for (const ilp::Sensor& x : plain)
        under += in_sofa(x.position + Vec3(0, 0.01f, 0)) || in_counter(x.position + Vec3(0, 0.01f, 0)) ||
                 in_slab(x.position + Vec3(0, 0.01f, 0));
    CHECK(k.sampling.regions[0].unreachable == under);
    CHECK(under > 30);
}

TEST_CASE("goal placement: parsed, applied, and refused with the field named") {
    const ilp::Goal g = floor_goal(
        10, "{\"mount\": {\"material\": \"ceiling\", \"facing\": \"down\", \"offset\": 0.02}, \"min_distance_goal\": 0.4, "
            "\"box\": {\"min\": [0, 0, 0], \"max\": [4, 2.5, 3]}, \"keep_unreachable\": true}");
    REQUIRE(g.placement.mount);
    CHECK(g.placement.mount->materials == std::vector<std::string>{"ceiling"});
    CHECK(g.placement.mount->facing == "down");
    CHECK(*g.placement.mount_offset == doctest::Approx(0.02));
    CHECK(*g.placement.keep_unreachable);
    const ilp::CandidateOptions o = ilp::apply_placement({}, g.placement);
    CHECK(o.mounting.has_value());
    CHECK(o.mounting_offset == doctest::Approx(0.02));
    CHECK(o.min_distance_goal == doctest::Approx(0.4));
    CHECK(o.min_distance_geometry == doctest::Approx(0.05));  // not stated: the default
    REQUIRE(o.box);
    CHECK(o.box->hi.x == doctest::Approx(4));
    auto error_of = [](const std::string& placement) -> std::string {
        try {
            floor_goal(10, placement);
        } catch (const ilp::Error& e) {
            return e.what();
        }
        return "";
    };
    CHECK(error_of("{\"mount\": {\"offset\": -1}}").find("placement.mount.offset: must be > 0") != std::string::npos);
    CHECK(error_of("{\"mount\": {\"materal\": \"x\"}}").find("placement.mount.materal: unknown key") != std::string::npos);
    CHECK(error_of("{\"min_distance_goal\": -0.1}").find("placement.min_distance_goal: must be >= 0") != std::string::npos);
    CHECK(error_of("{\"outside\": 1}").find("placement.outside: expected true or false") != std::string::npos);
    CHECK(error_of("{\"mount\": {\"facing\": \"down\"}, \"near_geometry\": 0.3}").find("contradict") != std::string::npos);
    CHECK(error_of("[1]").find("placement: expected an object") != std::string::npos);
}

TEST_CASE("every light of every method is admissible, free and on a ceiling mount") {
    const ilp::Scene s = furnished_flat();
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(s);
    for (const bool mounted : {false, true}) {
        const ilp::Goal goal =
            floor_goal(200, mounted ? "{\"mount\": {\"material\": \"ceiling\", \"facing\": \"down\", \"offset\": 0.05}}" : "");
        ilp::CandidateOptions co = ilp::apply_placement({}, goal.placement);
        co.target_count = 3000;
        const ilp::ReachableSensors r = ilp::sample_reachable_sensors(s, goal, co);
        co.space = r.space;
        const ilp::CandidateSet c = ilp::CandidateSet::build(s, r.sensors, co);
        CHECK(c.mounted() == mounted);
        const ilp::ContributionMatrix m = ilp::compute_contributions(*est, c, r.sensors);
        for (const char* method : {"coverage", "greedy", "nnls-threshold", "hld"}) {
            CAPTURE(mounted);
            CAPTURE(method);
            ilp::SolveOptions so;
            so.method = method;
            so.annealing_iterations = 200;
            const ilp::LightDesign d = ilp::solve(r.sensors, c, m, ilp::ColumnSource(*est, r.sensors), so);
            REQUIRE(!d.lights.empty());
            CHECK(d.bound_error > 0);
            CHECK(d.bound_error <= d.error + 0.5);  // refinement off the grid may dip just below
            for (const ilp::Light& l : d.lights) {
                const Vec3 p = l.position;
                CAPTURE(p.x);
                CAPTURE(p.y);
                CAPTURE(p.z);
                CHECK(c.admissible(p));
                // Independently of the library's geometry: in the flat, not in a solid, clear of
                // the surfaces, away from the goal.
                CHECK(in_flat(p));
                CHECK_FALSE(in_sofa(p));
                CHECK_FALSE(in_counter(p));
                CHECK_FALSE((p.x > 4 - 0.049f && p.x < 4.1f + 0.049f && !(p.z > 1.049f && p.z < 1.951f)));
                float nearest = std::numeric_limits<float>::infinity();
                for (const ilp::Sensor& x : r.sensors) nearest = std::min(nearest, length(x.position - p));
                CHECK(nearest >= 0.5f);
                if (mounted) CHECK(std::fabs(p.y - 2.45f) <= 1e-3f);  // on the ceiling at its offset
                else CHECK(p.y <= 2.5f - 0.049f);
            }
        }
    }
}

TEST_CASE("ground truth on a ceiling mount: the demo's lights at the mount offset come back exactly, furnished or not") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    for (const char* scene_name : {"apartment.obj", "apartment-furnished.obj"}) {
        CAPTURE(scene_name);
        // The demo must load: it ships with the repository.
        const ilp::Scene s = ilp::Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/" + scene_name);
        ilp::Goal g = ilp::Goal::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment-ground-truth.json");
        for (auto& l : g.lights) l.position.y = 2.55f;  // 5 cm under the 2.6 m ceilings
        g.placement.mount = ilp::Selector{};
        g.placement.mount->materials = {"ceiling"};
        g.placement.mount->facing = "down";
        g.placement.mount_offset = 0.05f;
        g.sensor_count = 300;
        auto est = reg.create("direct");
        est->set_scene(s);
        ilp::CandidateOptions co = ilp::apply_placement({}, g.placement);
        co.target_count = 8000;  // a third of the default grid: the recovery is exact already
        ilp::ReachableSensors r = ilp::sample_reachable_sensors(s, g, co);
        ilp::apply_ground_truth(g, *est, r.sensors);
        co.space = r.space;
        const ilp::CandidateSet c = ilp::CandidateSet::build(s, r.sensors, co);
        for (const auto& l : g.lights) CHECK(c.admissible(l.position));
        const ilp::ContributionMatrix m = ilp::compute_contributions(*est, c, r.sensors);
        const ilp::LightDesign d = ilp::solve(r.sensors, c, m, ilp::ColumnSource(*est, r.sensors));
        CHECK(d.lights.size() == g.lights.size());
        CHECK(d.error < 0.1);
        for (const ilp::GroundTruthLight& t : g.lights) {
            float nearest = std::numeric_limits<float>::infinity();
            for (const ilp::Light& l : d.lights) nearest = std::min(nearest, length(l.position - t.position));
            CHECK(nearest < 0.01f);
        }
        for (const ilp::Light& l : d.lights) CHECK(std::fabs(l.position.y - 2.55f) <= 1e-3f);
    }
}
