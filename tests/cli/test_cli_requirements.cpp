// `ilp solve` and `ilp render` with a requirements goal on the demo apartment: a compliant
// design with watts, the compliance keys of report.json, and an infeasible brief refused with
// its region named.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {

std::string req_demo(const char* name) { return std::string(ILP_SOURCE_DIR) + "/demo/" + name; }

int req_run(const std::string& args, const std::string& log) { return ilp::test::run_ilp(args, log, log); }

std::string req_text(const std::string& path) { return ilp::test::read_text(path); }

std::string req_temp_dir() {
    const fs::path dir = fs::temp_directory_path() / ("ilp_cli_req_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir.string();
}

}  // namespace

TEST_CASE("cli: a requirements brief is met with watts per light, and render reports its compliance") {
    const std::string dir = req_temp_dir();
    const std::string scene = req_demo("apartment.obj"), goal = req_demo("apartment-requirements.json");
    // --positions elimination: this test is about the report and the render; the default route
    // choice (best of both) has its own tests (tests/unit/test_requirements_solve.cpp).
    REQUIRE(req_run("solve --scene " + scene + " --goal " + goal +
                        " --sensors 240 --candidates 4000 --gi off --positions elimination --out " + dir + "/result.json",
                    dir + "/solve.log") == 0);
    const std::string log = req_text(dir + "/solve.log");
    MESSAGE(log.substr(log.find("lights, installed") == std::string::npos ? 0 : log.find("lights, installed") - 4, 400));
    CHECK(log.find("compliant at 960 independent sensors") != std::string::npos);
    // --gi off: designed and judged on direct light, and the summary says so.
    CHECK(log.find("direct light only (no interreflection)") != std::string::npos);
    CHECK(log.find("GI re-solve") == std::string::npos);
    const auto d = nlohmann::json::parse(req_text(dir + "/result.json"));
    CHECK(d["method"] == "requirements-lp");
    double watts = 0;
    for (const auto& l : d["lights"]) {
        REQUIRE(l.contains("watts"));
        watts += l["watts"].get<double>();
    }
    CHECK(watts == doctest::Approx(d["installed_watts"].get<double>()).epsilon(1e-6));
    CHECK(watts > 0);
    // The design evaluated against the goal by `ilp render`: every region's numbers and verdict.
    REQUIRE(req_run("render --scene " + scene + " --goal " + goal + " --design " + dir + "/result.json --size 48x36 --plan-width 300 --out " +
                        dir + "/render",
                    dir + "/render.log") == 0);
    const auto r = nlohmann::json::parse(req_text(dir + "/render/report.json"));
    REQUIRE(r.contains("compliant"));
    CHECK(r["maintenance_factor"].get<double>() == doctest::Approx(0.8));
    REQUIRE(r["regions"].size() == 6);
    for (const auto& g : r["regions"]) {
        CHECK(g.contains("mean"));
        CHECK(g.contains("min"));
        CHECK(g.contains("uniformity_u0"));
        REQUIRE(g.contains("compliant"));
        CHECK(g["maintained"].get<double>() == doctest::Approx(0.8 * g["mean"].get<double>()));
        if (g["compliant"].get<bool>())
            CHECK(g["maintained"].get<double>() >= g["required"]["maintained"].get<double>() * (1 - 1e-6));
    }
    CHECK(req_text(dir + "/render/report.txt").find("Requirements (maintenance factor 0.80") != std::string::npos);
    // An isolux plan per region, named in both reports.
    for (const auto& g : r["regions"]) {
        REQUIRE(g.contains("isolux_plan"));
        const std::string png = dir + "/render/" + g["isolux_plan"].get<std::string>();
        CHECK(fs::exists(png));
        CHECK(fs::file_size(png) > 1000);
    }
    CHECK(fs::exists(dir + "/render/isolux_2_kitchen.png"));
    CHECK(req_text(dir + "/render/report.txt").find("isolux plan of kitchen: isolux_2_kitchen.png") != std::string::npos);
    fs::remove_all(dir);
}

TEST_CASE("cli: an infeasible requirements brief is refused naming the region, nothing written") {
    const std::string dir = req_temp_dir();
    nlohmann::json g = nlohmann::json::parse(req_text(req_demo("apartment-requirements.json")));
    for (auto& l : g["luminaires"]) l["photometry"] = req_demo(l["photometry"].get<std::string>().c_str());
    g["regions"][1]["maintained"] = 200000;  // the kitchen at 200 klx
    {
        std::ofstream out(dir + "/infeasible.json");
        out << g.dump(2);
    }
    const int rc = req_run("solve --scene " + req_demo("apartment.obj") + " --goal " + dir +
                               "/infeasible.json --sensors 120 --candidates 2000 --out " + dir + "/result.json",
                           dir + "/solve.log");
    const std::string log = req_text(dir + "/solve.log");
    MESSAGE(log);
    CHECK(rc != 0);
    CHECK(log.find("region 'kitchen'") != std::string::npos);
    CHECK(log.find("short") != std::string::npos);
    CHECK(log.find("region 'living area'") == std::string::npos);
    CHECK(!fs::exists(dir + "/result.json"));
    fs::remove_all(dir);
}

TEST_CASE("cli: with the scene's albedo the requirements design is re-solved with interreflection") {
    // The demo has MTL albedo: --gi auto runs the GI re-solve (a few paths per sensor here).
    const std::string dir = req_temp_dir();
    const std::string scene = req_demo("apartment.obj"), goal = req_demo("apartment-requirements.json");
    REQUIRE(req_run("solve --scene " + scene + " --goal " + goal +
                        " --sensors 80 --candidates 800 --gi-samples 16 --gi-light-paths 0 --positions elimination --out " +
                        dir + "/result.json",
                    dir + "/solve.log") == 0);
    const std::string log = req_text(dir + "/solve.log");
    MESSAGE(log.substr(0, std::min<size_t>(log.size(), 1600)));
    CHECK(log.find("illuminance with interreflection (GI: pathtrace, 16 paths per sensor") != std::string::npos);
    CHECK(log.find("gi round 1: ") != std::string::npos);
    // The GI design's watts against the direct design it started from.
    const size_t at = log.find("lights, installed ");
    const size_t before = log.find("the direct-light design before the GI re-solve: ");
    REQUIRE(at != std::string::npos);
    REQUIRE(before != std::string::npos);
    const double gi_w = std::stod(log.substr(at + std::string("lights, installed ").size()));
    const std::string tail = log.substr(before);
    const double direct_w = std::stod(tail.substr(tail.find("lights, ") + 8));
    MESSAGE("GI " << gi_w << " W, direct " << direct_w << " W");
    CHECK(gi_w < direct_w);
    CHECK(gi_w > 0.5 * direct_w);
    const auto d = nlohmann::json::parse(req_text(dir + "/result.json"));
    CHECK(d["installed_watts"].get<double>() == doctest::Approx(gi_w).epsilon(1e-3));
    fs::remove_all(dir);
}

TEST_CASE("cli: --positions picks the LP search's route, records it, and refuses another word") {
    const std::string dir = req_temp_dir();
    const std::string scene = req_demo("apartment.obj"), goal = req_demo("apartment-requirements.json");
    REQUIRE(req_run("solve --scene " + scene + " --goal " + goal + " --gi off --sensors 120 --candidates 800 --positions coverage --out " +
                        dir + "/result.json",
                    dir + "/solve.log") == 0);
    const std::string log = req_text(dir + "/solve.log");
    MESSAGE(log.substr(0, std::min<size_t>(log.size(), 2000)));
    CHECK(log.find("coverage round 1: coverage: |P_initial| = ") != std::string::npos);
    CHECK(log.find("cut search by LP power") != std::string::npos);
    CHECK(log.find("elimination round") == std::string::npos);
    const auto d = nlohmann::json::parse(req_text(dir + "/result.json"));
    CHECK(d["options"]["requirements_positions"] == "coverage");
    double watts = 0;
    for (const auto& l : d["lights"]) watts += l["watts"].get<double>();
    CHECK(d["installed_watts"].get<double>() == doctest::Approx(watts));
    CHECK(req_run("solve --scene " + scene + " --goal " + goal + " --gi off --positions nearest", dir + "/bad.log") != 0);
    CHECK(req_text(dir + "/bad.log").find("--positions must be best, elimination or coverage") != std::string::npos);
    fs::remove_all(dir);
}
