// `ilp solve` with the interreflection stage: on by default for a scene with MTL albedo, off
// with --estimator direct given (and said so in the summary); the design records its GI
// estimator so that `ilp render` evaluates it the same way and reports the same error.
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

namespace {

std::string gi_slurp(const std::string& path) { return ilp::test::read_text(path); }

int gi_run(const std::string& args, const std::string& out) { return ilp::test::run_ilp(args, out, out + ".err"); }

std::string gi_option(const nlohmann::json& d, const std::string& key) {
    const auto& o = d["options"];
    if (o.is_object()) return o.contains(key) ? o[key].get<std::string>() : std::string();
    for (const auto& kv : o)
        if (kv[0] == key) return kv[1].get<std::string>();
    return {};
}

}  // namespace

TEST_CASE("cli: solve adds the GI stage where the scene has albedo and render reproduces its error") {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("ilp_cli_gi_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string data = std::string(ILP_SOURCE_DIR) + "/tests/data/partitions/";
    const std::string common = "solve --scene " + data + "partitions.obj --goal " + data +
                               "partitions-truth.json --sensors 120 --candidates 800 --threads 2 --gi-samples 128 --gi-light-paths 256";
    const std::string gi_json = (dir / "gi.json").string();
    REQUIRE(gi_run(common + " --out " + gi_json, (dir / "gi.txt").string()) == 0);
    const std::string text = gi_slurp((dir / "gi.txt").string());
    CHECK(text.find("with interreflection (pathtrace, 128 paths per sensor, 2 bounces)") != std::string::npos);
    CHECK(text.find("GI stage: the design searched on direct light") != std::string::npos);
    const nlohmann::json d = nlohmann::json::parse(gi_slurp(gi_json));
    CHECK(gi_option(d, "gi") == "true");
    CHECK(gi_option(d, "gi_estimator") == "pathtrace");
    CHECK(gi_option(d, "gi_estimator_options").find("samples=128") != std::string::npos);
    // The known lights are reachable: the GI design comes close to them under GI.
    CHECK(d["error_percent"].get<double>() < 10.0);

    // ilp render picks the recorded GI estimator and reports the same error.
    const std::string render = (dir / "render").string();
    REQUIRE(gi_run("render --scene " + data + "partitions.obj --goal " + data + "partitions-truth.json --design " +
                       gi_json + " --size 32x24 --plan-width 32 --out " + render,
                   (dir / "render.txt").string()) == 0);
    const nlohmann::json report = nlohmann::json::parse(gi_slurp(render + "/report.json"));
    CHECK(report["estimator"] == "pathtrace");
    CHECK(report["illumination"].get<std::string>().find("with interreflection") == 0);
    CHECK(report["error_percent"].get<double>() == doctest::Approx(d["error_percent"].get<double>()).epsilon(1e-4));
    CHECK(fs::exists(render + "/sensors.csv"));

    // --estimator direct given: direct light only, and the summary says so.
    REQUIRE(gi_run(common + " --estimator direct --out " + (dir / "direct.json").string(),
                   (dir / "direct.txt").string()) == 0);
    CHECK(gi_slurp((dir / "direct.txt").string()).find("direct light only (no interreflection)") != std::string::npos);
    CHECK(gi_option(nlohmann::json::parse(gi_slurp((dir / "direct.json").string())), "gi") == "false");
    CHECK(gi_run(common + " --gi sometimes", (dir / "bad.txt").string()) == 2);

    // The same OBJ without its material library has no albedo: direct light only, said so.
    {
        std::ifstream in(data + "partitions.obj");
        std::ofstream out((dir / "bare.obj").string());
        for (std::string line; std::getline(in, line);)
            if (line.rfind("mtllib", 0) != 0) out << line << "\n";
    }
    REQUIRE(gi_run("solve --scene " + (dir / "bare.obj").string() + " --goal " + data +
                       "partitions-truth.json --sensors 120 --candidates 800 --threads 2 --out " +
                       (dir / "bare.json").string(),
                   (dir / "bare.txt").string()) == 0);
    CHECK(gi_slurp((dir / "bare.txt").string()).find("direct light only (no interreflection): the scene has no material albedo") !=
          std::string::npos);
    CHECK(gi_option(nlohmann::json::parse(gi_slurp((dir / "bare.json").string())), "gi") == "false");
    fs::remove_all(dir);
}

TEST_CASE("cli: annealing improves cuts on path-traced contributions (partition floor, 16 paths)") {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("ilp_cli_gi_anneal_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string data = std::string(ILP_SOURCE_DIR) + "/tests/data/partitions/";
    const std::string out = (dir / "a.json").string();
    REQUIRE(gi_run("solve --scene " + data + "partitions.obj --goal " + data +
                       "partitions-truth.json --estimator pathtrace --estimator-option samples=16 "
                       "--estimator-option seed=3 --estimator-option share=1 --estimator-option low_discrepancy=0 "
                       "--estimator-option adaptive=0 "
                       "--sensors 200 --candidates 1400 --no-refine --threads 2 --out " + out,
                   (dir / "a.txt").string()) == 0);
    const nlohmann::json d = nlohmann::json::parse(gi_slurp(out));
    // The plain estimator (share=1 low_discrepancy=0 adaptive=0): the light count before refinement depends
    // on the estimator's noise. With the default (Sobol, paths shared by 64 sensors) the annealed
    // cuts improve too, but the unrefined count over seeds 1-5 was 15, 6, 7, 21, 8 (the error
    // keeps falling past eight lights: 2.6 % at 15, 1.7 % at 21); refined, seeds 1 and 4 came
    // back with the eight true lights at 0.002 % and 0.000 %. The plain estimator gave eight for
    // all five seeds.
    // The eight true lights, found by the cut search alone (no refinement); every annealed cut
    // ends below its tree error (measured on 1,400 admissible candidates: 8-9 % lower on the
    // smaller cuts; on the earlier 2,000-cell grid 18.7 % -> 8.7 % at eight lights).
    CHECK(d["lights"].size() == 8);
    size_t annealed = 0;
    for (const auto& c : d["cuts"]) {
        if (c["annealed_error_percent"].is_null()) continue;
        ++annealed;
        CAPTURE(c["light_count"].get<int>());
        CHECK(c["annealed_error_percent"].get<double>() < 0.95 * c["tree_error_percent"].get<double>());
        const auto& conv = c["convergence_runs"];  // [[best error, iterations], ...]
        CHECK(conv.back()[0].get<double>() < conv.front()[0].get<double>());
    }
    CHECK(annealed >= 3);
    CHECK(d["error_percent"].get<double>() < 0.6 * d["cuts"][7]["tree_error_percent"].get<double>());
    fs::remove_all(dir);
}
