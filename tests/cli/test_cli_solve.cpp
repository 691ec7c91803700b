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

namespace fs = std::filesystem;

namespace {

std::string demo(const char* name) { return std::string(ILP_SOURCE_DIR) + "/demo/" + name; }

// Runs `ilp solve` on the demo ground truth at test size; returns the exit status.
int solve(const std::string& out, const std::string& extra) {
    const std::string cmd = std::string(ILP_CLI_PATH) + " solve --scene " + demo("apartment.obj") +
                            " --goal " + demo("apartment-ground-truth.json") +
                            " --sensors 150 --candidates 3000 --out " + out + " " + extra +
                            " > /dev/null 2> " + out + ".err";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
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

    REQUIRE(solve(dir + "/r.json", "--lights 10 --render " + dir + "/render") == 0);
    for (const char* f : {"result.png", "plan_result.png", "error.png", "design.gltf", "report.json",
                          "plot_cuts.svg"})
        CHECK_MESSAGE(fs::exists(dir + "/render/" + f), f);
    fs::remove_all(dir);
}
