// `ilp solve` end to end on the demo apartment: the ground-truth experiment through the CLI, the
// same design from the `opencl` estimator as from `direct` (their contributions agree), the
// baselines through --method, and --render writing its folder.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {

std::string demo(const char* name) { return std::string(ILP_SOURCE_DIR) + "/demo/" + name; }

// Runs `ilp solve` on the demo ground truth at test size, direct light only (the GI stage has
// its own tests, test_cli_gi.cpp); returns the exit status.
int solve(const std::string& out, const std::string& extra) {
    return ilp::test::run_ilp("solve --scene " + demo("apartment.obj") + " --goal " + demo("apartment-ground-truth.json") +
                                  " --sensors 150 --candidates 3000 --gi off --out " + out + " " + extra,
                              "/dev/null", out + ".err");
}

nlohmann::json read_json(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

std::string temp_dir() {
    const fs::path dir = fs::temp_directory_path() / ("ilp_cli_solve_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir.string();
}

}  // namespace

TEST_CASE("cli: solve recovers the demo's known lights, opencl gives the design direct gives") {
    const std::string dir = temp_dir();
    REQUIRE(solve(dir + "/direct.json", "--estimator direct") == 0);
    const auto d = read_json(dir + "/direct.json");
    CHECK(d["method"] == "coverage");
    CHECK(d["flux_unit"] == "lm");
    const size_t lights = d["lights"].size();
    CHECK(lights >= 9);
    CHECK(lights <= 11);
    CHECK(d["error_percent"].get<double>() < 2.0);

    // The OpenCL plugin is optional (ILP_BUILD_OPENCL); where it is built, PoCL runs it here.
    if (fs::exists(std::string(ILP_PLUGIN_DIR) + "/estimator_opencl.so")) {
        REQUIRE(solve(dir + "/opencl.json", "--estimator opencl") == 0);
        const auto o = read_json(dir + "/opencl.json");
        // Same visibility, float sums in another order (kernel vs host loop): the estimates agree
        // to ~1e-6 relative, so the solve takes the same path and ends at the same lights, each
        // within a millimetre and 0.1 % of flux (bit equality would test summation order).
        REQUIRE(o["lights"].size() == d["lights"].size());
        for (size_t k = 0; k < lights; ++k) {
            const auto& a = o["lights"][k];
            const auto& b = d["lights"][k];
            CAPTURE(k);
            for (int c = 0; c < 3; ++c) {
                CHECK(std::abs(a["position"][c].get<double>() - b["position"][c].get<double>()) < 1e-3);
                const double fb = b["flux"][c].get<double>();
                CHECK(std::abs(a["flux"][c].get<double>() - fb) <= 1e-3 * std::max(1.0, std::abs(fb)));
            }
        }
        CHECK(std::abs(o["error_percent"].get<double>() - d["error_percent"].get<double>()) < 0.05);
    } else {
        MESSAGE("estimator_opencl not built: skipping the opencl == direct comparison");
    }
    fs::remove_all(dir);
}

TEST_CASE("cli: solve --method runs a baseline, --render writes the designer's folder") {
    const std::string dir = temp_dir() + "_m";
    fs::create_directories(dir);
    REQUIRE(solve(dir + "/greedy.json", "--method greedy --no-refine") == 0);
    CHECK(read_json(dir + "/greedy.json")["method"] == "greedy");
    CHECK(solve(dir + "/bad.json", "--method simulated-guessing") == 1);
    CHECK_FALSE(fs::exists(dir + "/bad.json"));

    // The folder's contents, not the design's quality: a short annealing, no refinement.
    REQUIRE(solve(dir + "/r.json", "--lights 10 --iterations 100 --no-refine --render-size 80x60 --render-plan-width 96 --render " +
                                       dir + "/render") == 0);
    for (const char* f : {"result.png", "plan_result.png", "error.png", "design.gltf", "report.json",
                          "plot_cuts.svg"})
        CHECK_MESSAGE(fs::exists(dir + "/render/" + f), f);
    fs::remove_all(dir);
}

TEST_CASE("cli: the demo brief puts every light on a ceiling and furniture cavities are reported and drawn") {
    const std::string dir = temp_dir();
    auto run = [&](const std::string& scene, const std::string& out, const std::string& extra) {
        const std::string cmd = std::string(ILP_CLI_PATH) + " solve --scene " + demo(scene.c_str()) + " --goal " +
                                demo("apartment-goal.json") + " --sensors 200 --gi off --out " + out + " " + extra + " > " +
                                out + ".out 2> " + out + ".err";
        const int rc = std::system(cmd.c_str());
        return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    };
    // The quick start's brief: mounted on the ceilings (y = 2.6) at the goal file's offset 0.05.
    REQUIRE(run("apartment.obj", dir + "/brief.json", "--candidates 1500") == 0);
    const auto d = read_json(dir + "/brief.json");
    REQUIRE(d["lights"].size() > 3);
    for (const auto& l : d["lights"]) CHECK(std::fabs(l["position"][1].get<double>() - 2.55) <= 1e-3);
    CHECK(d["bound_error_percent"].get<double>() > 0);
    CHECK(d["bound_error_percent"].get<double>() <= d["error_percent"].get<double>() + 0.5);
    for (const auto& r : d["regions"]) CHECK(r["unreachable_fraction"].get<double>() == 0.0);  // no floor under furniture

    // The furnished flat (floors under open-bottomed furniture): the cavities' share is reported
    // per region and drawn; the lights still all on the ceilings.
    const std::string render = dir + "/furnished";
    // No refinement here and below (the first run refined on the mount); thumbnail pictures.
    REQUIRE(run("apartment-furnished.obj", dir + "/furnished.json",
                "--candidates 1500 --no-refine --render-size 80x60 --render-plan-width 96 --render " + render) == 0);
    const auto f = read_json(dir + "/furnished.json");
    for (const auto& l : f["lights"]) CHECK(std::fabs(l["position"][1].get<double>() - 2.55) <= 1e-3);
    // The bedroom (regions[2]): bed 2.0 x 2.25 m and wardrobe 0.8 x 1.55 m of a 4.35 x 3.35 m floor.
    const double bedroom = f["regions"][2]["unreachable_fraction"].get<double>();
    CHECK(bedroom == doctest::Approx((2.0 * 2.25 + 0.8 * 1.55) / (4.35 * 3.35)).epsilon(0.25));
    CHECK(f["regions"][5]["unreachable_fraction"].get<double>() == 0.0);  // the corridor has no furniture
    std::ifstream out(dir + "/furnished.json.out");
    std::stringstream text;
    text << out.rdbuf();
    CHECK(text.str().find("bedroom floor: ") != std::string::npos);
    CHECK(text.str().find("of its area no admissible light reaches") != std::string::npos);
    CHECK(fs::exists(render + "/plan_reachable.png"));

    // --no-mount frees the lights: then they are no longer all on the ceiling.
    REQUIRE(run("apartment.obj", dir + "/free.json", "--no-mount --candidates 1500 --no-refine") == 0);
    const auto g = read_json(dir + "/free.json");
    size_t off_ceiling = 0;
    for (const auto& l : g["lights"]) off_ceiling += std::fabs(l["position"][1].get<double>() - 2.55) > 1e-3;
    CHECK(off_ceiling > 0);
    fs::remove_all(dir);
}

TEST_CASE("cli: a luminaire brief gives rated lights with watts, a schedule, spot lights, and render reproduces it") {
    const std::string dir = temp_dir() + "_lum";
    fs::create_directories(dir);
    // A small brief (two rooms' floors) and a short annealing (100 iterations per cut) so the test
    // stays short: downlights and spots on the ceilings.
    const std::string goal = dir + "/goal.json";
    std::ofstream(goal) << R"({"unit": "lx", "sensors": 150,
      "luminaires": [
        {"name": "downlight", "photometry": ")" << demo("downlight.ies") << R"(", "watts": 11,
         "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}},
        {"name": "spot", "photometry": ")" << demo("spot30.ldt") << R"(", "watts": 8, "max_count": 2,
         "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}}],
      "regions": [{"name": "living", "material": "floor", "group": "floor_living", "facing": "up", "target": 150},
                  {"name": "kitchen", "material": "floor", "group": "floor_kitchen", "facing": "up", "target": 250}]})";
    const std::string out = dir + "/render/result.json";
    const std::string cmd = std::string(ILP_CLI_PATH) + " solve --scene " + demo("apartment.obj") + " --goal " + goal +
                            " --candidates 2000 --gi-samples 256 --gi-light-paths 256 --iterations 100 --out " + out + " --render " + dir +
                            "/render --render-size 80x60 --render-plan-width 96 > " + dir +
                            "/solve.out 2> " + dir + "/solve.err";
    int rc = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(rc));
    REQUIRE(WEXITSTATUS(rc) == 0);
    const auto d = read_json(out);
    REQUIRE(d["lights"].size() > 0);
    // The demo has albedo: the luminaires' fluxes were re-fitted with interreflection, within
    // their ratings (the checks below hold for the GI design).
    CHECK(d["options"].value("gi", "") == "true");
    std::ifstream summary(dir + "/solve.out");
    const std::string summary_text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
    CHECK(summary_text.find("with interreflection") != std::string::npos);
    double watts = 0;
    size_t spots = 0;
    for (const auto& l : d["lights"]) {
        CHECK(std::fabs(l["position"][1].get<double>() - 2.58) <= 1e-3);  // on a ceiling, at the offset
        const std::string type = l["luminaire"];
        const double flux_max = type == "spot" ? 800 : 1200;
        CHECK(l["flux"][1].get<double>() <= flux_max * 1.0001);        // within its rating
        CHECK(l["aim"][1].get<double>() == doctest::Approx(-1.0));    // aimed down
        CHECK(l["dimming"].get<double>() == doctest::Approx(l["flux"][1].get<double>() / flux_max).epsilon(1e-3));
        CHECK(l["watts"].get<double>() == doctest::Approx((type == "spot" ? 8 : 11) * l["dimming"].get<double>()));
        watts += l["watts"].get<double>();
        spots += type == "spot";
    }
    CHECK(spots <= 2);  // max_count
    double schedule_watts = 0;
    for (const auto& r : d["schedule"]) schedule_watts += r["watts"].get<double>();
    CHECK(d["installed_watts"].get<double>() == doctest::Approx(watts));
    CHECK(d["installed_watts"].get<double>() == doctest::Approx(schedule_watts));
    CHECK(d["watts_per_m2"].get<double>() > 0);
    // The report carries the schedule; the glTF has spot lights naming their luminaire.
    const auto report = read_json(dir + "/render/report.json");
    CHECK(report["schedule"].size() == 2);
    const auto gltf = read_json(dir + "/render/design.gltf");
    const auto& lights = gltf["extensions"]["KHR_lights_punctual"]["lights"];
    REQUIRE(lights.size() == d["lights"].size());
    for (const auto& l : lights) {
        CHECK(l["type"] == "spot");
        CHECK(l["spot"]["outerConeAngle"].get<double>() > l["spot"]["innerConeAngle"].get<double>());
        CHECK(l["extras"].contains("luminaire"));
        CHECK(l["extras"].contains("photometry"));
    }
    // ilp render --design re-evaluates the lights through their profiles: the same error.
    const std::string render = std::string(ILP_CLI_PATH) + " render --scene " + demo("apartment.obj") + " --goal " +
                               goal + " --design " + out + " --size 80x60 --plan-width 96 --out " + dir + "/again > " + dir + "/render.out 2> " +
                               dir + "/render.err";
    rc = std::system(render.c_str());
    REQUIRE(WIFEXITED(rc));
    REQUIRE(WEXITSTATUS(rc) == 0);
    const auto again = read_json(dir + "/again/report.json");
    CHECK(again["error_percent"].get<double>() == doctest::Approx(d["error_percent"].get<double>()).epsilon(1e-3));
    CHECK(again["error_percent"].get<double>() == doctest::Approx(report["error_percent"].get<double>()).epsilon(1e-6));
    fs::remove_all(dir);
}

TEST_CASE("cli: a luminaire aimed \"free\" is aimed within its max_tilt") {
    const std::string dir = temp_dir() + "_free";
    fs::create_directories(dir);
    const std::string goal = dir + "/goal.json";
    std::ofstream(goal) << R"({"unit": "lx", "sensors": 50,
      "luminaires": [{"name": "spot", "photometry": ")" << demo("spot30.ldt") << R"(", "aim": "free", "max_tilt": 30,
                      "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}}],
      "regions": [{"material": "floor", "group": "floor_living", "facing": "up", "target": 150}]})";
    const std::string cmd = std::string(ILP_CLI_PATH) + " solve --scene " + demo("apartment.obj") + " --goal " + goal +
                            " --candidates 300 --out " + dir + "/r.json > /dev/null 2> " + dir + "/err";
    const int rc = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(rc));
    REQUIRE(WEXITSTATUS(rc) == 0);
    const auto r = read_json(dir + "/r.json");
    REQUIRE(r["lights"].size() > 0);
    for (const auto& l : r["lights"]) {
        const double x = l["aim"][0].get<double>(), y = l["aim"][1].get<double>(), z = l["aim"][2].get<double>();
        CHECK(std::sqrt(x * x + y * y + z * z) == doctest::Approx(1.0).epsilon(1e-5));
        CHECK(std::acos(std::min(1.0, -y)) * 180 / 3.14159265358979 <= 30.0 + 1e-3);  // the demo is +y up
        CHECK(l["luminaire"].get<std::string>() == "spot");
    }
    fs::remove_all(dir);
}
