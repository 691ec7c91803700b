// write_design_outputs and `ilp render`: every file is there, readable, and says what it shows.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "ilp/design_outputs.hpp"
#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/output.hpp"
#include "ilp/render.hpp"
#include "ilp/scene.hpp"
#include "support/temp_dir.hpp"
#include "unit/test_render_support.hpp"

using namespace ilp_test;
namespace fs = std::filesystem;

using ilp::test::slurp;

TEST_CASE("render: write_design_outputs writes every picture, plot, glTF, report and sensor cloud") {
    const ilp::Scene scene = floor_scene(true);
    ilp::Goal goal;
    goal.unit = "lx";
    goal.sensor_count = 100;
    ilp::GoalRegion r;
    r.name = "floor";
    r.select.materials = {"floor"};
    r.select.facing = "up";
    r.target = ilp::Rgb(200);
    goal.regions = {r};
    const ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    ilp::LightDesign d;
    d.lights = {{{-2, 2.5f, -2}, ilp::Rgb(5000), -1}, {{2, 2.5f, 2}, ilp::Rgb(5000), -1}};
    d.error = 30;
    ExactDirect est;
    est.set_scene(scene);
    const std::string dir = (fs::temp_directory_path() / "ilp_design_outputs_test").string();
    fs::remove_all(dir);
    ilp::DesignOutputOptions o;
    o.width = 160;
    o.height = 120;
    o.plan_width = 200;
    const ilp::DesignOutputs out = ilp::write_design_outputs(dir, scene, goal, sensors, d, est, o);
    for (const char* name : {"goal.png", "result.png", "error.png", "plan_goal.png", "plan_result.png",
                             "plan_error.png", "plot_cuts.svg", "plot_annealing.svg", "design.gltf", "report.txt",
                             "report.json", "sensors_goal.ply", "sensors_result.ply", "sensors_error.ply", "sensors.csv"}) {
        CAPTURE(name);
        CHECK(fs::exists(fs::path(dir) / name));
    }
    CHECK(out.files.size() == 15);
    const ilp::Image img = ilp::decode_png(dir + "/result.png");
    CHECK(img.width == 160);
    CHECK(img.height > 120);  // picture + legend strip
    const ilp::Image plan = ilp::decode_png(dir + "/plan_result.png");
    CHECK(plan.width == 200);
    const auto j = nlohmann::json::parse(slurp(dir + "/report.json"));
    CHECK(j["goal_unit"] == "lx");
    CHECK(j["flux_unit"] == "lm");  // filled in from the goal when the design left it empty
    CHECK(j["regions"][0]["sensors"].get<size_t>() == sensors.size());
    CHECK(out.report.regions.at(0).mean > 0);
    CHECK(slurp(dir + "/sensors_result.ply").rfind("ply\n", 0) == 0);
    CHECK(slurp(dir + "/design.gltf").find("KHR_lights_punctual") != std::string::npos);

    // Inputs are never overwritten.
    ilp::DesignOutputOptions guard = o;
    guard.protected_inputs = {dir + "/report.txt"};
    CHECK_THROWS_AS(ilp::write_design_outputs(dir, scene, goal, sensors, d, est, guard), ilp::Error);
    fs::remove_all(dir);
}

TEST_CASE("render: `ilp render` renders the demo apartment with the direct plugin") {
    const std::string src = ILP_SOURCE_DIR;
    if (!fs::exists(src + "/demo/apartment.obj") || !fs::exists(std::string(ILP_PLUGIN_DIR))) {
        MESSAGE("demo apartment or plugin folder absent: skipping the `ilp render` test");
        return;
    }
    const std::string dir = (fs::temp_directory_path() / "ilp_render_cli_test").string();
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ilp::Goal truth = ilp::Goal::load(src + "/demo/apartment-ground-truth.json");
    ilp::LightDesign d;
    d.goal_unit = "lx";
    d.flux_unit = "lm";
    for (const auto& l : truth.lights) d.lights.push_back({l.position, l.flux, -1});
    ilp::write_design_json(dir + "/result.json", d);
    const std::string cmd = std::string(ILP_CLI_PATH) + " render --scene " + src + "/demo/apartment.obj --goal " + src +
                            "/demo/apartment-ground-truth.json --design " + dir + "/result.json --plugin-path " +
                            ILP_PLUGIN_DIR + " --size 200x150 --plan-width 240 --out " + dir + "/out > " + dir +
                            "/stdout.txt 2> " + dir + "/stderr.txt";
    const int rc = std::system(cmd.c_str());
    INFO(slurp(dir + "/stderr.txt"));
    REQUIRE(rc == 0);
    const std::string text = slurp(dir + "/stdout.txt");
    CHECK(text.find("living floor") != std::string::npos);
    // The design is the ground truth: the report's error is (numerically) zero.
    const auto j = nlohmann::json::parse(slurp(dir + "/out/report.json"));
    CHECK(j["error_percent"].get<double>() < 1e-3);
    CHECK(fs::exists(dir + "/out/plan_result.png"));
    // Bad camera text is a usage error naming the option.
    const std::string bad = std::string(ILP_CLI_PATH) + " render --scene " + src + "/demo/apartment.obj --goal " +
                            src + "/demo/apartment-ground-truth.json --design " + dir + "/result.json --camera 1,2 --out " +
                            dir + "/out2 > /dev/null 2> " + dir + "/bad.txt";
    CHECK(std::system(bad.c_str()) != 0);
    CHECK(slurp(dir + "/bad.txt").find("--camera") != std::string::npos);
    fs::remove_all(dir);
}
