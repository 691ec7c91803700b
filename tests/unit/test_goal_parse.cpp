// Goal files: the format is strict, because a silently ignored typo changes a lighting design.
#include <doctest/doctest.h>

#include <string>

#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "unit/test_strings.hpp"

using ilp::Goal;
using ilp::GoalKind;

namespace {

// The message of the ilp::Error that parsing `text` throws ("" when it parses).
std::string goal_parse_error(const std::string& text) {
    try {
        Goal::parse(text, "bad.json");
    } catch (const ilp::Error& e) {
        return e.what();
    }
    return "";
}

using ilp_test_strings::contains;

}  // namespace

TEST_CASE("goal: a regions goal with defaults and every region key") {
    Goal g = Goal::parse(R"({
      "unit": "lx", "sensors": 800, "seed": 7, "offset": 0.01,
      "regions": [
        {"name": "kitchen", "material": ["floor", "tile"], "group": "floor_kitchen",
         "box": {"min": [0, -1, 0], "max": [5, 1, 4]}, "facing": "up", "facing_tolerance": 10,
         "side": "back", "target": [100, 200, 300], "weight": 2, "sensors": 50},
        {"target": 0, "facing": [0, 0, -2]}
      ]})",
                         "g.json");
    CHECK(g.kind == GoalKind::Regions);
    CHECK(g.unit == "lx");
    CHECK(g.sensor_count == 800);
    CHECK(g.seed == 7);
    CHECK(g.offset == doctest::Approx(0.01));
    CHECK(g.source == "g.json");
    REQUIRE(g.regions.size() == 2);
    const auto& r = g.regions[0];
    CHECK(r.name == "kitchen");
    CHECK(r.select.materials == std::vector<std::string>{"floor", "tile"});
    CHECK(r.select.groups == std::vector<std::string>{"floor_kitchen"});
    REQUIRE(r.select.box.has_value());
    CHECK(r.select.box->hi.x == 5);
    CHECK(r.select.facing == "up");
    CHECK(r.select.facing_tolerance_deg == 10);
    CHECK(r.select.side == ilp::SideRule::Back);
    CHECK(r.target == ilp::Rgb(100, 200, 300));
    CHECK(r.weight == 2);
    CHECK(r.sensors == 50);
    // target 0 is legal ("keep this dark"); defaults fill the rest
    CHECK(g.regions[1].target == ilp::Rgb(0));
    CHECK(g.regions[1].name == "regions[1]");
    CHECK(g.regions[1].sensors == -1);
    CHECK(g.regions[1].select.facing == "0,0,-2");
    CHECK(g.regions[1].select.side == ilp::SideRule::Auto);

    Goal d = Goal::parse(R"({"regions": [{"target": 5}]})");
    CHECK(d.unit == "W/m^2");
    CHECK(d.sensor_count == 500);
    CHECK(d.seed == 1);
    CHECK(d.offset == doctest::Approx(1e-3));
}

TEST_CASE("goal: painted and ground-truth goals") {
    Goal p = Goal::parse(R"({"type": "painted", "paint_scale": 250, "unpainted": [0, 0, 0]})");
    CHECK(p.kind == GoalKind::Painted);
    CHECK(p.paint_scale == 250);
    REQUIRE(p.unpainted.has_value());
    CHECK(*p.unpainted == ilp::Rgb(0));
    REQUIRE(p.regions.size() == 1);  // default: every triangle
    CHECK(p.regions[0].select.materials.empty());

    Goal g = Goal::parse(R"({"type": "ground_truth", "unit": "lx",
        "lights": [{"position": [1, 2, 3], "flux": 1000}, {"position": [0, 2, 0], "flux": [10, 20, 30]}],
        "regions": [{"material": "floor", "sensors": 100}]})");
    CHECK(g.kind == GoalKind::GroundTruth);
    REQUIRE(g.lights.size() == 2);
    CHECK(g.lights[0].position == ilp::Vec3(1, 2, 3));
    CHECK(g.lights[0].flux == ilp::Rgb(1000));
    CHECK(g.lights[1].flux == ilp::Rgb(10, 20, 30));
    CHECK(g.regions[0].sensors == 100);
}

TEST_CASE("goal: malformed JSON reports line and column") {
    std::string e = goal_parse_error("{\n  \"sensors\": 10,\n  \"regions\": [ {\"target\": 1,, } ]\n}");
    CHECK(contains(e, "bad.json:3:"));
    CHECK(contains(e, "column"));
    CHECK(contains(e, "malformed JSON"));
}

TEST_CASE("goal: unknown keys are refused with their path and line") {
    std::string e = goal_parse_error("{\"sensors\": 10,\n \"sensor\": 3, \"regions\": [{\"target\": 1}]}");
    CHECK(contains(e, "bad.json:2:"));
    CHECK(contains(e, "sensor: unknown key"));
    CHECK(contains(e, "did you mean \"sensors\""));

    e = goal_parse_error("{\"regions\": [{\"target\": 1},\n\n {\"tagret\": 1}]}");
    CHECK(contains(e, "bad.json:3:"));
    CHECK(contains(e, "regions[1].tagret: unknown key"));
    CHECK(contains(e, "did you mean \"target\""));

    e = goal_parse_error(R"({"regions": [{"target": 1, "box": {"min": [0,0,0], "max": [1,1,1], "mid": 2}}]})");
    CHECK(contains(e, "regions[0].box.mid: unknown key"));
}

TEST_CASE("goal: wrong types name the field path") {
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1}, {"target": 1}, {"target": "bright"}]})"),
                   "regions[2].target: expected a number or [r,g,b]"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": [1, 2]}]})"), "regions[0].target: expected a number or [r,g,b]"));
    CHECK(contains(goal_parse_error(R"({"sensors": "many", "regions": [{"target": 1}]})"), "sensors: expected an integer"));
    CHECK(contains(goal_parse_error(R"({"regions": {"target": 1}})"), "regions: expected an array"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "material": 3}]})"), "regions[0].material: expected a name"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "facing": "sideways"}]})"), "regions[0].facing: unknown direction"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "side": "inside"}]})"), "regions[0].side: unknown side"));
    CHECK(contains(goal_parse_error(R"({"type": "lamps"})"), "type: unknown goal type"));
    CHECK(contains(goal_parse_error("[1, 2]"), "top level"));
}

TEST_CASE("goal: out-of-range values are refused") {
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": -1}]})"), "regions[0].target: must be >= 0"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": [1, -0.5, 1]}]})"), "regions[0].target: must be >= 0"));
    CHECK(contains(goal_parse_error("{\"regions\": [\n{\"target\": 1e999}]}"), "bad.json:2: invalid JSON: number overflow"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "weight": 0}]})"), "regions[0].weight: must be > 0"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "weight": -2}]})"), "regions[0].weight: must be > 0"));
    CHECK(contains(goal_parse_error(R"({"sensors": 0, "regions": [{"target": 1}]})"), "sensors: must lie in 1 .. 10000000"));
    CHECK(contains(goal_parse_error(R"({"sensors": 20000000, "regions": [{"target": 1}]})"), "sensors: must lie in"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "sensors": -5}]})"), "regions[0].sensors: must lie in"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "sensors": 2.5}]})"), "regions[0].sensors: expected an integer"));
    CHECK(contains(goal_parse_error(R"({"seed": -1, "regions": [{"target": 1}]})"), "seed: expected a non-negative integer"));
    CHECK(contains(goal_parse_error(R"({"offset": -0.1, "regions": [{"target": 1}]})"), "offset: must be >= 0"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "facing_tolerance": 120}]})"), "facing_tolerance"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "facing": [0, 0, 0]}]})"), "zero length"));
    CHECK(contains(goal_parse_error(R"({"regions": [{"target": 1, "box": {"min": [1,0,0], "max": [0,1,1]}}]})"),
                   "regions[0].box: min must not exceed max"));
}

TEST_CASE("goal: what each goal type requires and refuses") {
    CHECK(contains(goal_parse_error(R"({"regions": [{"material": "floor"}]})"), "regions[0]: missing \"target\""));
    CHECK(contains(goal_parse_error(R"({"unit": "lx"})"), "a regions goal needs at least one region"));
    CHECK(contains(goal_parse_error(R"({"regions": []})"), "a regions goal needs at least one region"));
    CHECK(contains(goal_parse_error(R"({"type": "ground_truth"})"), "needs at least one light"));
    CHECK(contains(goal_parse_error(R"({"type": "ground_truth", "lights": []})"), "needs at least one light"));
    CHECK(contains(goal_parse_error(R"({"type": "ground_truth", "lights": [{"position": [0, 1, 0], "flux": -3}]})"),
                   "lights[0].flux: must be >= 0"));
    CHECK(contains(goal_parse_error(R"({"type": "ground_truth", "lights": [{"position": [0, 1], "flux": 3}]})"),
                   "lights[0].position: expected [x, y, z]"));
    CHECK(contains(goal_parse_error(R"({"type": "ground_truth", "lights": [{"flux": 3}]})"), "lights[0]: missing \"position\""));
    CHECK(contains(goal_parse_error(R"({"type": "ground_truth", "lights": [{"position": [0,0,0], "flux": 1}],
                                   "regions": [{"target": 3}]})"),
                   "regions[0].target"));
    CHECK(contains(goal_parse_error(R"({"lights": [{"position": [0,0,0], "flux": 1}], "regions": [{"target": 3}]})"),
                   "lights: only a ground_truth goal"));
    CHECK(contains(goal_parse_error(R"({"paint_scale": 2, "regions": [{"target": 3}]})"), "paint_scale: only a painted goal"));
    CHECK(contains(goal_parse_error(R"({"type": "painted", "paint_scale": 0})"), "paint_scale: must be > 0"));
    CHECK(contains(goal_parse_error(R"({"type": "painted", "unpainted": 0})"), "unpainted: expected [r,g,b]"));
}

TEST_CASE("goal: files are named in every error") {
    try {
        Goal::load("/nonexistent/goal.json");
        FAIL("no error");
    } catch (const ilp::Error& e) {
        CHECK(contains(e.what(), "/nonexistent/goal.json"));
        CHECK(e.file() == "/nonexistent/goal.json");
    }
    std::string e = goal_parse_error(R"({"regions": [{"target": -1}]})");
    CHECK(e.rfind("bad.json:", 0) == 0);
}

TEST_CASE("goal: the demo goal files and the test goals parse") {
    for (const char* f : {"/demo/apartment-goal.json", "/demo/apartment-ground-truth.json",
                          "/tests/data/goals/box-room-floor.json"}) {
        CAPTURE(f);
        Goal g = Goal::load(std::string(ILP_SOURCE_DIR) + f);
        CHECK(!g.regions.empty());
    }
}

TEST_CASE("goal: flux units follow the goal unit") {
    CHECK(ilp::flux_unit_for("lx") == "lm");
    CHECK(ilp::flux_unit_for("W/m^2") == "W");
    CHECK(ilp::flux_unit_for("fc") == "lm");
    CHECK(ilp::flux_unit_for("cd/m^2") == "cd/m^2\xC2\xB7m^2");
}
