// Hostile input through the `ilp` program: exit status 1 for bad input (ilp::Error), 2 for bad
// usage, the message on stderr naming file / line / field, stdout clean, and no output file
// created, half-written or overwritten when a run fails. Also: the memory budget refuses a
// matrix that would not fit, with the estimate and the option that lowers it.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace ilp::hostile;

TEST_CASE("hostile: bad scene and goal files exit 1 with file:line on stderr and write nothing") {
    Room d;
    d.write("cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2");
    d.write("badgoal.json", "{\"regions\": [{\"group\": \"floor\",\n \"target\": -5}]}");
    d.write("typo.json", "{\"regions\": [{\"group\": \"floor\", \"target\": 5}],\n \"sensor\": 10}");
    d.write("names.json", "{\"regions\": [{\"group\": \"flor\", \"target\": 5}]}");
    const std::vector<std::string> before = d.entries();
    struct Case {
        std::string args, says;
    };
    const Case cases[] = {
        {"--scene cut.obj --goal goal.json", "error: cut.obj:4: a face needs at least 3 vertices, got 2"},
        {"--scene room.obj --goal badgoal.json", "error: badgoal.json:2: regions[0].target: must be >= 0"},
        {"--scene room.obj --goal typo.json", "error: typo.json:2: sensor: unknown key (did you mean \"sensors\"?)"},
        {"--scene room.obj --goal names.json", "error: names.json: regions[0]: unknown group 'flor'; room.obj has 3 groups"},
        {"--scene absent.obj --goal goal.json", "error: absent.obj: no such file"},
        {"--scene room.obj --goal absent.json", "error: absent.json: cannot open the goal file"},
    };
    for (const char* cmd : {"sensors", "contributions", "solve"}) {
        for (const Case& c : cases) {
            CAPTURE(cmd);
            CAPTURE(c.args);
            const std::string out = std::string(cmd) == "solve" ? " --out result.json" :
                                    std::string(cmd) == "sensors" ? " --out sensors.ply" : "";
            const CliResult r = run_cli(d.path, std::string(cmd) + " " + c.args + out);
            CHECK(r.status == 1);
            CHECK(has(r.err, "ilp " + std::string(cmd) + ": " + c.says));
            CHECK(d.entries() == before);  // no result, no temporary file
        }
    }
}

TEST_CASE("hostile: usage errors exit 2 naming the option, before reading any file") {
    Room d;
    struct Case {
        std::string args, says;
    };
    const Case cases[] = {
        {"solve --scene room.obj", "the option '--goal' is required"},
        {"solve --scene room.obj --goal goal.json --lights 5 --max-lights 2", "--lights exceeds --max-lights"},
        {"solve --scene room.obj --goal goal.json --eps-opt 0", "--eps-opt must be a fraction in (0, 1]"},
        {"solve --scene room.obj --goal goal.json --eps-opt nan", "--eps-opt must be a fraction in (0, 1]"},
        {"solve --scene room.obj --goal goal.json --sensors -3", "--sensors must lie in 0 .. 10000000"},
        {"sensors --scene room.obj --goal goal.json --sensors 10000001", "--sensors must lie in 0 .. 10000000"},
        {"solve --scene room.obj --goal goal.json --sensors 1000000000000", "the argument ('1000000000000') for option '--sensors' is invalid"},
        {"solve --scene room.obj --goal goal.json --candidates 1e12", "the argument ('1e12') for option '--candidates' must be a whole number >= 0"},
        {"contributions --scene room.obj --goal goal.json --cell-size nan", "--cell-size must be >= 0"},
        {"contributions --scene room.obj --goal goal.json --box 0 0 0 1 1", "--box needs 6 numbers"},
        {"contributions --scene room.obj --goal goal.json --scale -1", "--scale must be a positive number"},
        {"contributions --scene room.obj --goal goal.json --up w", "--up: unknown axis 'w'"},
        {"contributions --scene room.obj --goal goal.json --memory-budget 0", "--memory-budget must be a positive number of GiB"},
        {"contributions --scene room.obj --goal goal.json --memory-budget inf", "--memory-budget must be a positive number of GiB"},
        {"contributions --scene room.obj --goal goal.json --estimator-option =3", "--estimator-option"},
    };
    for (const Case& c : cases) {
        CAPTURE(c.args);
        const CliResult r = run_cli(d.path, c.args);
        CHECK(r.status == 2);
        CHECK(has(r.err, c.says));
        CHECK(has(r.err, "(see: ilp "));
    }
}

TEST_CASE("hostile: absurd candidate counts through the CLI exit 1 with the cell count") {
    Room d;
    const CliResult r = run_cli(d.path, "contributions " + d.sg() + " --candidates 1000000000000");
    CHECK(r.status == 1);
    CHECK(has(r.err, "error: room.obj: candidates: a cell size of"));
    CHECK(has(r.err, "cells; use a larger cell_size or a smaller target_count"));
}

TEST_CASE("hostile: broken estimator plugins through the CLI exit 1 naming the estimator") {
    // The loader's own tests (tests/plugin/test_plugin_registry.cpp) cover each fixture; here the
    // same failures must reach a user as exit 1 with the plugin's message.
    Room d;
    const std::string fixtures = std::string(" --plugin-path ") + ILP_TEST_PLUGIN_DIR;
    CliResult r = run_cli(d.path, "contributions " + d.sg() + fixtures + " --estimator test_failing");
    CHECK(r.status == 1);
    CHECK(has(r.err, "ilp contributions: error: estimator test_failing: failing fixture refuses to be created"));
    r = run_cli(d.path, "solve " + d.sg() + fixtures + " --estimator test_nan --out result.json");
    CHECK(r.status == 1);
    // test_nan writes NaN or a negative value depending on the light; either is refused.
    CHECK(has(r.err, "ilp solve: error: estimator test_nan: returned "));
    CHECK(has(r.err, " as irradiance (light "));
    CHECK(!fs::exists(d.file("result.json")));
    // Files that are no plugin at all are refused with a reason, and asking for them fails.
    r = run_cli(d.path, "contributions " + d.sg() + fixtures + " --estimator no_entry");
    CHECK(r.status == 1);
    CHECK(has(r.err, "no usable estimator plugin named 'no_entry'"));
}

TEST_CASE("hostile: --out never overwrites an input, however it is spelled") {
    Room d;
    const std::string scene = slurp(d.file("room.obj")), goal = slurp(d.file("goal.json"));
    fs::create_directories(d.file("sub"));
    fs::create_symlink(d.file("goal.json"), d.file("link.json"));
    const char* spellings[] = {"goal.json", "./goal.json", "sub/../goal.json", "link.json", "room.obj"};
    for (const char* out : spellings) {
        CAPTURE(out);
        CliResult r = run_cli(d.path, "solve " + d.sg() + " --candidates 300 --sensors 20 --min-distance-goal 0.3 --sweeps 1 --out " + out);
        CHECK(r.status == 1);
        CHECK(has(r.err, "refusing to overwrite an input file with an output"));
        CHECK(!has(r.err, "candidates (cell"));  // refused before any sensor or candidate was made
        r = run_cli(d.path, "sensors " + d.sg() + " --out " + out);
        CHECK(r.status == 1);
        CHECK(has(r.err, "refusing to overwrite an input file with an output"));
    }
    CHECK(slurp(d.file("room.obj")) == scene);
    CHECK(slurp(d.file("goal.json")) == goal);
    CHECK(fs::is_symlink(d.file("link.json")));
    std::vector<std::string> expected = {"goal.json", "link.json", "room.mtl", "room.obj", "sub"};
    CHECK(d.entries() == expected);
}

TEST_CASE("hostile: a scene path that is not UTF-8 is refused before the solve, not after") {
    Room d;
    // A Latin-1 file name: valid for the file system, not for the JSON design that records it.
    fs::copy_file(d.file("room.obj"), d.file("r\xe9sidence.obj"));
    CliResult r = run_cli(d.path, "solve --scene r\xe9sidence.obj --goal goal.json --candidates 300 --sensors 20 "
                                  "--min-distance-goal 0.3 --sweeps 1 --out result.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "design: options.scene is not valid UTF-8 (byte 0xE9 at offset 1)"));
    CHECK(!has(r.err, "candidates (cell"));
    CHECK(!fs::exists(d.file("result.json")));
    // Without --out nothing records the name, and the solve runs.
    r = run_cli(d.path, "solve --scene r\xe9sidence.obj --goal goal.json --candidates 300 --sensors 20 "
                        "--min-distance-goal 0.3 --sweeps 1");
    CHECK(r.status == 0);
}

TEST_CASE("hostile: a failed solve leaves an existing result untouched") {
    Room d;
    d.write("result.json", "previous result\n");
    d.write("bad.json", "{\"regions\": [{\"group\": \"floor\", \"target\": 1, \"facing\": \"+x\", \"facing_tolerance\": 0}]}");
    const CliResult r = run_cli(d.path, "solve --scene room.obj --goal bad.json --out result.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "error: bad.json: regions[0] selects no triangles of room.obj"));
    CHECK(slurp(d.file("result.json")) == "previous result\n");
    // An output folder that does not exist: the whole solve is not wasted silently, and nothing
    // is created anywhere.
    const CliResult r2 = run_cli(d.path, "solve " + d.sg() + " --candidates 300 --sensors 20 --min-distance-goal 0.3 --sweeps 1 --out nowhere/result.json");
    CHECK(r2.status == 1);
    CHECK(has(r2.err, "error: nowhere/result.json: output folder does not exist"));
    CHECK(!fs::exists(d.file("nowhere")));
}

TEST_CASE("hostile: ilp contributions refuses a matrix over the memory budget, with the estimate") {
    Room d;
    const CliResult r = run_cli(d.path, "contributions " + d.sg() + " --candidates 2000 --min-distance-goal 0.3 --memory-budget 0.000001");
    CHECK(r.status == 1);
    CHECK(has(r.err, "ilp contributions: error: the contribution matrix of "));
    CHECK(has(r.err, " sensors needs "));
    CHECK(has(r.err, "GiB, over the memory budget of 9.99e-07 GiB: use fewer candidates (a larger cell size) or fewer sensors, "
                     "or raise the budget (memory_budget_bytes; ilp --memory-budget)"));
    CHECK(!has(r.out, "matrix:"));  // refused before computing
}

// The refusal names --memory-budget, so `ilp solve` must take it (as `ilp contributions` does).
TEST_CASE("hostile: ilp solve refuses a matrix over --memory-budget") {
    Room d;
    const CliResult r = run_cli(d.path, "solve " + d.sg() + " --candidates 2000 --min-distance-goal 0.3 --memory-budget 0.000001 --out r.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "ilp solve: error: the contribution matrix of "));
    CHECK(has(r.err, "over the memory budget of 9.99e-07 GiB"));
    CHECK(!fs::exists(d.file("r.json")));
}
