// Hostile goal files: malformed JSON, wrong types, unknown keys (refused: goal_parse.cpp's
// documented policy), unknown names, regions selecting nothing, negative / NaN / huge targets,
// absurd sensor and candidate counts. Each asserts the exact message with file, line and field.
#include <doctest/doctest.h>

#include <string>

#include "hostile/hostile_support.hpp"
#include "ilp/candidates.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"

using ilp::Goal;
using namespace ilp::hostile;

namespace {

ilp::Scene room() {
    // Floor (material "floor", group "floor") and a ceiling (material "white", group "ceiling").
    return ilp::Scene::from_triangles({{0, 0, 0}, {4, 0, 0}, {4, 0, 4}, {0, 0, 4}, {0, 3, 0}, {4, 3, 0}, {4, 3, 4}, {0, 3, 4}},
                                      {{{0, 3, 2}, 0, 0}, {{0, 2, 1}, 0, 0}, {{4, 5, 6}, 1, 1}, {{4, 6, 7}, 1, 1}},
                                      {{"floor", ilp::Rgb(0.5f)}, {"white", ilp::Rgb(0.8f)}}, {"floor", "ceiling"}, {},
                                      ilp::UpAxis::Y, "room.obj");
}

}  // namespace

TEST_CASE("hostile: malformed goal JSON gives line and column") {
    CHECK(has(parse_error(""), "g.json:1: column 1: malformed JSON: "));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1}]"), "g.json:1: column 28: malformed JSON: "));
    CHECK(has(parse_error("{\n\"regions\": [{\"target\": 1}],\n}"), "g.json:3: column 1: malformed JSON: "));
    // JSON has no NaN / Infinity literals: a goal cannot smuggle one in.
    CHECK(has(parse_error("{\"regions\": [{\"target\": NaN}]}"), "g.json:1: column 25: malformed JSON: "));
    CHECK(has(parse_error("{\"regions\": [{\n\"target\": -Infinity}]}"), "g.json:2: column 12: malformed JSON: "));
    // Binary garbage, and a byte-order mark followed by nothing.
    CHECK(has(parse_error(std::string("\0\x01\x02", 3)), "g.json:1: column 1: malformed JSON: "));
    CHECK(has(parse_error("\xEF\xBB\xBF"), "g.json:1: column 4: malformed JSON: "));
    // Invalid UTF-8 inside a string.
    CHECK(has(parse_error("{\"regions\": [{\"name\": \"\xff\", \"target\": 1}]}"), "g.json:1: column 24: malformed JSON: "));
}

TEST_CASE("hostile: wrong types and unknown keys name the field path and its line") {
    CHECK(has(parse_error("{\"type\": 3}"), "g.json:1: type: expected a string"));
    CHECK(has(parse_error("{\"unit\": \"\", \"regions\": [{\"target\": 1}]}"), "g.json:1: unit: must not be empty"));
    CHECK(has(parse_error("{\"seed\": 1.5, \"regions\": [{\"target\": 1}]}"), "g.json:1: seed: expected a non-negative integer"));
    CHECK(has(parse_error("{\"sensors\": true, \"regions\": [{\"target\": 1}]}"), "sensors: expected an integer count"));
    CHECK(has(parse_error("{\"regions\": [\n{\"target\": 1, \"weight\": \"heavy\"}]}"),
              "g.json:2: regions[0].weight: expected a number"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"box\": [0, 1]}]}"),
              "regions[0].box: expected {\"min\": [x,y,z], \"max\": [x,y,z]}"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"group\": []}]}"),
              "regions[0].group: expected a name or a non-empty array of names"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"group\": [\"a\", 2]}]}"), "regions[0].group[1]: expected a string"));
    CHECK(has(parse_error("{\"regions\": [7]}"), "regions[0]: expected a region object {...}"));
    // Unknown keys are refused (a typo must not silently change a design), with a suggestion.
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1}],\n\"seeds\": 2}"),
              "g.json:2: seeds: unknown key (did you mean \"seed\"?)"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"colour\": [1, 1, 1]}]}"),
              "regions[0].colour: unknown key; expected one of: name, material, group, box"));
    // Duplicate keys are refused (nlohmann would keep the last one silently): see
    // "hostile: duplicate keys are refused" for the full set.
    CHECK(has(parse_error("{\"sensors\": 5, \"sensors\": 7, \"regions\": [{\"target\": 1}]}"),
              "g.json:1: sensors: duplicate key (first given on line 1)"));
}

TEST_CASE("hostile: negative, NaN-like, and float-overflowing targets are refused") {
    CHECK(has(parse_error("{\"regions\": [{\"target\": -0.001}]}"), "g.json:1: regions[0].target: must be >= 0 (got -0.001000)"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": [1, 1, -1]}]}"), "regions[0].target: must be >= 0 (got -1.000000)"));
    // Finite in double, infinite in float: refused rather than turned into inf.
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1e300}]}"), "regions[0].target: expected a finite number"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": [1, 1e39, 1]}]}"), "regions[0].target[1]: expected a finite number"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"weight\": 1e-50}]}"), "regions[0].weight: must be > 0"));
    CHECK(has(parse_error("{\"offset\": 1e300, \"regions\": [{\"target\": 1}]}"), "offset: expected a finite number"));
    CHECK(has(parse_error("{\"type\": \"ground_truth\", \"lights\": [{\"position\": [0, 1e39, 0], \"flux\": 1}]}"),
              "lights[0].position[1]: expected a finite number"));
    // Out of the JSON reader's double range: reported with the line of the literal.
    CHECK(has(parse_error("{\"regions\": [\n\n{\"target\": 1e400}]}"), "g.json:3: invalid JSON: number overflow"));
}

TEST_CASE("hostile: absurd sensor counts are refused before any allocation") {
    CHECK(has(parse_error("{\"sensors\": 1e12, \"regions\": [{\"target\": 1}]}"), "g.json:1: sensors: must lie in 1 .. 10000000"));
    CHECK(has(parse_error("{\"sensors\": 18446744073709551615, \"regions\": [{\"target\": 1}]}"), "sensors: must lie in 1 .. 10000000"));
    CHECK(has(parse_error("{\"sensors\": -1, \"regions\": [{\"target\": 1}]}"), "sensors: must lie in 1 .. 10000000"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"sensors\": 1e12}]}"), "regions[0].sensors: must lie in 1 .. 10000000"));
    // Each region within the limit, their sum not.
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"sensors\": 6000000}, {\"target\": 1, \"sensors\": 6000000}]}"),
              "regions: the regions ask for 12000000 sensors in all; at most 10000000"));
}

TEST_CASE("hostile: absurd candidate counts are refused with the cell count, not allocated") {
    ilp::Scene s = room();
    Goal g = Goal::parse(R"({"sensors": 20, "regions": [{"group": "floor", "facing": "up", "target": 1}]})", "g.json");
    ilp::SensorSet sensors = ilp::sample_sensors(s, g);
    ilp::CandidateOptions o;
    o.target_count = size_t(1e12);
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "room.obj: candidates: a cell size of"));
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "cells; use a larger cell_size or a smaller target_count"));
    o.target_count = SIZE_MAX;
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "cells; use a larger cell_size"));
    o.target_count = 100;
    o.cell_size = 1e-9f;
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "room.obj: candidates: a cell size of 1e-09 gives"));
    o.cell_size = -1;
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "room.obj: candidates: cell_size must be >= 0"));
    o.cell_size = std::numeric_limits<float>::quiet_NaN();
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "room.obj: candidates: cell_size must be >= 0"));
    o.cell_size = 0;
    o.target_count = 0;
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "target_count must be > 0 when cell_size is 0"));
}

TEST_CASE("hostile: unknown material and group names list what the scene has") {
    ilp::Scene s = room();
    Goal g = Goal::parse(R"({"regions": [{"name": "kitchen", "material": "flor", "target": 1}]})", "g.json");
    std::string e = hostile_error([&] { ilp::sample_sensors(s, g); });
    CHECK(has(e, "g.json: regions[0] \"kitchen\": unknown material 'flor'; room.obj has 2 materials: "));
    CHECK(has(e, "floor"));
    g = Goal::parse(R"({"regions": [{"target": 1}, {"group": ["floor", "cieling"], "target": 1}]})", "g.json");
    e = hostile_error([&] { ilp::sample_sensors(s, g); });
    CHECK(has(e, "g.json: regions[1]: unknown group 'cieling'; room.obj has 2 groups: "));
    CHECK(has(e, "ceiling"));
}

TEST_CASE("hostile: regions that select nothing are named, before any sensor is placed") {
    ilp::Scene s = room();
    // Every criterion valid, their AND empty: the floor faces up (facing is unoriented: "down"
    // would select it too), not along x.
    Goal g = Goal::parse(R"({"regions": [{"name": "floor", "group": "floor", "target": 1},
                                         {"name": "upside", "group": "floor", "facing": "+x", "facing_tolerance": 0, "target": 1}]})",
                         "g.json");
    CHECK(has(hostile_error([&] { ilp::sample_sensors(s, g); }),
              "g.json: regions[1] \"upside\" selects no triangles of room.obj (check its material / group / box / facing)"));
    g = Goal::parse(R"({"regions": [{"box": {"min": [10, 10, 10], "max": [11, 11, 11]}, "target": 1}]})", "g.json");
    CHECK(has(hostile_error([&] { ilp::sample_sensors(s, g); }), "g.json: regions[0] selects no triangles of room.obj"));
    // A painted goal on a scene without colours.
    g = Goal::parse(R"({"type": "painted"})", "p.json");
    CHECK(has(hostile_error([&] { ilp::sample_sensors(s, g); }), "p.json: a painted goal needs a scene with vertex colours, and room.obj has none"));
}

TEST_CASE("hostile: goal files that cannot be read name the path") {
    TempDir d;
    CHECK(has(hostile_error([&] { Goal::load(d.file("absent.json")); }), "absent.json: cannot open the goal file"));
    fs::create_directories(d.file("folder.json"));
    std::string e = hostile_error([&] { Goal::load(d.file("folder.json")); });
    CHECK(has(e, "folder.json"));
    // A huge goal file of garbage is a JSON error with a position, not a hang.
    std::string junk(1 << 20, '[');
    e = hostile_error([&] { Goal::load(d.write("deep.json", junk)); });
    CHECK(has(e, "deep.json:1: column"));
}
