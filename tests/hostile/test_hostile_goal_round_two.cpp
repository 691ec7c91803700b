// Hostile goal files, round two (issue #18): balanced deep nesting, duplicate keys, goal files
// that are no plain file (FIFO, device, folder), oversized goals, unknown units, duplicate
// region names, too few shared sensors, targets that would overflow, regions that contradict
// each other, ground-truth lights that reach nothing.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include <string>

#include "hostile/hostile_support.hpp"
#include "ilp/goal.hpp"
#include "ilp/output.hpp"

using ilp::Goal;
using namespace ilp::hostile;

namespace {

std::string nest(size_t depth) {
    return "{\"type\":\"regions\",\"regions\":" + std::string(depth, '[') + std::string(depth, ']') + "}";
}

}  // namespace

TEST_CASE("hostile: balanced deep nesting is refused at once with its line and column") {
    // 200,000 levels crashed the reader (SIGSEGV after 35 s, 3.1 GB); 30,000 took 3 GB.
    for (size_t depth : {65, 30000, 200000}) {
        CAPTURE(depth);
        CHECK(has(parse_error(nest(depth)), "g.json:1: column 92: JSON nested deeper than 64 levels"));
    }
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1,\n \"box\": " + std::string(100, '{') + "}]}"),
              "g.json:2: column 70: JSON nested deeper than 64 levels"));
    // 63 levels inside the top-level object is still only a type error, not a depth error.
    CHECK(has(parse_error(nest(62)), "regions[0]: expected a region object {...}"));
    // Designs go through the same guard.
    const std::string design = hostile_error([&] { ilp::design_from_json(nest(200000), "d.json"); });
    CHECK(has(design, "d.json:1: column 92: JSON nested deeper than 64 levels"));
}

TEST_CASE("hostile: balanced deep nesting through the CLI exits 1 naming the file") {
    Room d;
    d.write("deep.json", nest(200000));
    const CliResult r = run_cli(d.path, "solve --scene room.obj --goal deep.json --out result.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "ilp solve: error: deep.json:1: column 92: JSON nested deeper than 64 levels"));
    CHECK(!fs::exists(d.file("result.json")));
}

TEST_CASE("hostile: duplicate keys are refused with their path and both lines") {
    // "target": 300, "target": 0 made the living floor dark (nlohmann keeps the last).
    CHECK(has(parse_error("{\"regions\": [{\"group\": \"floor\",\n \"target\": 300,\n \"target\": 0}]}"),
              "g.json:3: regions[0].target: duplicate key (first given on line 2)"));
    CHECK(has(parse_error("{\"unit\": \"lx\", \"regions\": [{\"target\": 1}], \"unit\": \"fc\"}"),
              "g.json:1: unit: duplicate key (first given on line 1)"));
    // The same key spelled with an escape is the same key.
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"\\u0074arget\": 2}]}"),
              "regions[0].target: duplicate key"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"box\": {\"min\": [0,0,0], \"min\": [1,1,1], \"max\": [2,2,2]}}]}"),
              "regions[0].box.min: duplicate key"));
    // The same key in two different objects is fine; so is a key-like string value.
    Goal g = Goal::parse("{\"regions\": [{\"name\": \"target\", \"target\": 1}, {\"target\": 2}]}", "g.json");
    CHECK(g.regions.size() == 2);
}

TEST_CASE("hostile: a goal that is a FIFO, a device or a folder is refused without reading") {
    Room d;
    REQUIRE(::mkfifo(d.file("fifo.json").c_str(), 0600) == 0);
    fs::create_directories(d.file("folder.json"));
    struct Case {
        std::string goal, says;
    };
    const Case cases[] = {
        {"fifo.json", "fifo.json: is a FIFO (named pipe), not a goal file (give a plain file)"},  // blocked forever
        {"/dev/zero", "/dev/zero: is a character device, not a goal file"},                        // grew past 3.6 GB
        {"folder.json", "folder.json: is a folder, not a goal file"},                              // "malformed JSON"
    };
    for (const Case& c : cases) {
        CAPTURE(c.goal);
        CHECK(has(hostile_error([&] { Goal::load(c.goal[0] == '/' ? c.goal : d.file(c.goal)); }),
                  c.says));
        const CliResult r = run_cli(d.path, "solve --scene room.obj --goal " + c.goal + " --out result.json");
        CHECK(r.status == 1);
        CHECK(has(r.err, "ilp solve: error: " + c.says));
        CHECK(!fs::exists(d.file("result.json")));
    }
    CHECK(has(hostile_error([] { Goal::load(""); }), "the goal file path is empty"));
}

TEST_CASE("hostile: oversized goals are refused before any sampling") {
    // 1.3 M regions ran past 60 s at 2.1 GB printing nothing.
    std::string many = "{\"sensors\": 20000, \"regions\": [";
    for (int i = 0; i < 10001; ++i) many += std::string(i ? "," : "") + "{\"target\": 1}";
    many += "]}";
    CHECK(has(parse_error(many), "g.json:1: regions: the goal has 10001 regions; at most 10000"));
    // A file past 32 MiB is refused by its size, unread.
    Room d;
    {
        std::ofstream f(d.file("huge.json"), std::ios::binary);
        f << "{\"regions\": [";
        const std::string pad(1 << 20, ' ');
        for (int i = 0; i < 33; ++i) f << pad;
        f << "]}";
    }
    CHECK(has(hostile_error([&] { Goal::load(d.file("huge.json")); }), "huge.json: the goal file is 34603023 bytes; at most 32 MiB"));
}

TEST_CASE("hostile: unknown units, duplicate region names and too few shared sensors are refused") {
    CHECK(has(parse_error("{\"unit\": \"furlongs\", \"regions\": [{\"target\": 1}]}"),
              "g.json:1: unit: unknown unit 'furlongs' (expected lx, fc or W/m^2)"));
    CHECK(has(parse_error("{\"regions\": [{\"name\": \"a\", \"target\": 1},\n{\"name\": \"a\", \"target\": 2}]}"),
              "g.json:2: regions[1].name: duplicate region name 'a' (regions[0] has it too)"));
    // "sensors": 100 with 1,000 regions silently used 1,000 sensors.
    std::string regions;
    for (int i = 0; i < 1000; ++i) regions += std::string(i ? "," : "") + "{\"target\": 1}";
    CHECK(has(parse_error("{\"sensors\": 100, \"regions\": [" + regions + "]}"),
              "g.json:1: sensors: 100 sensors cannot cover the 1000 regions that share them"));
    CHECK(has(parse_error("{\"regions\": [" + regions + "]}"),
              "regions: 500 (the default) sensors cannot cover the 1000 regions that share them"));
    // Regions with their own counts do not share.
    std::string own;
    for (int i = 0; i < 200; ++i) own += std::string(i ? "," : "") + "{\"target\": 1, \"sensors\": 2}";
    CHECK(Goal::parse("{\"sensors\": 1, \"regions\": [" + own + "]}", "g.json").regions.size() == 200);
}

TEST_CASE("hostile: a target or light flux that would overflow the design is refused") {
    // 1e38 was accepted; fluxes overflowed to inf and result.json held "flux":[null,null,null].
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1e38}]}"), "g.json:1: regions[0].target: must be at most 1e9 (got 9.999999680285692e+37)"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": [1, 2e9, 1]}]}"), "regions[0].target: must be at most 1e9"));
    CHECK(has(parse_error("{\"type\": \"ground_truth\", \"lights\": [{\"position\": [0,0,0], \"flux\": 1e30}]}"),
              "lights[0].flux: must be at most 1e12"));
    CHECK(has(parse_error("{\"regions\": [{\"target\": 1, \"weight\": 1e30}]}"), "regions[0].weight: must be at most 1e6"));
    CHECK(Goal::parse("{\"regions\": [{\"target\": 1e9}]}", "g.json").regions[0].target.r == 1e9f);
}

TEST_CASE("hostile: regions that ask different targets of the same triangles are warned about") {
    Room d;
    d.write("clash.json", R"({"unit": "lx", "sensors": 40, "regions": [
        {"name": "lit", "group": "floor", "target": 300},
        {"name": "dark", "material": "floor", "target": 0}]})");
    d.write("agree.json", R"({"unit": "lx", "sensors": 40, "regions": [
        {"name": "lit", "group": "floor", "target": 300},
        {"name": "also", "material": "floor", "target": 300}]})");
    CliResult r = run_cli(d.path, "sensors --scene room.obj --goal clash.json");
    CHECK(r.status == 0);
    CHECK(has(r.err, "warning: clash.json: regions[1] \"dark\" and regions[0] \"lit\" share 2 triangle(s) but ask for "
                     "different targets (0.000000 vs 300.000000)"));
    r = run_cli(d.path, "sensors --scene room.obj --goal agree.json");
    CHECK(r.status == 0);
    CHECK(!has(r.err, "share"));
}

TEST_CASE("hostile: ground-truth lights that reach no sensor say so") {
    Room d;
    // Outside the closed box: no sensor on the floor sees it.
    d.write("truth.json", R"({"type": "ground_truth", "unit": "lx", "sensors": 30,
        "regions": [{"group": "floor", "facing": "up"}],
        "lights": [{"position": [50, 50, 50], "flux": 1000}]})");
    const CliResult r = run_cli(d.path, "solve --scene room.obj --goal truth.json --candidates 300 --out r.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "error: truth.json: lights: the 1 ground-truth light(s) reach none of the 30 sensors"));
    CHECK(!has(r.err, "every target is zero"));
    CHECK(!fs::exists(d.file("r.json")));
}
