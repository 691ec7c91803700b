// `ilp solve --cache DIR`: the first run writes the cache; a run with an edited target reuses the
// matrix and starts from the cached design (stderr says so, the design records it); a changed
// scene file recomputes and names what changed; a corrupt matrix file is named in a warning,
// recomputed and rewritten; inputs are never touched. The demo flat at test size, direct light.
#include <doctest/doctest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {

std::string demo_file(const char* name) { return std::string(ILP_SOURCE_DIR) + "/demo/" + name; }

std::string text_of(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct CacheRun {
    int status;
    std::string err;
    nlohmann::json design;
};

CacheRun solve_cached(const fs::path& dir, const std::string& scene, const std::string& goal, const std::string& tag) {
    const std::string out = (dir / ("result-" + tag + ".json")).string(), err = (dir / ("err-" + tag + ".txt")).string();
    CacheRun r;
    r.status = ilp::test::run_ilp("solve --scene " + scene + " --goal " + goal +
                                      " --sensors 80 --candidates 600 --lights 8 --iterations 100 --gi off --threads 2 --cache " +
                                      (dir / "cache").string() + " --out " + out,
                                  "/dev/null", err);
    r.err = text_of(err);
    if (r.status == 0) r.design = nlohmann::json::parse(text_of(out));
    return r;
}

std::string option(const nlohmann::json& design, const std::string& key) {
    for (const auto& kv : design.at("options"))
        if (kv.is_array() && kv.size() == 2 && kv[0] == key) return kv[1].get<std::string>();
    if (design.at("options").is_object() && design.at("options").contains(key))
        return design.at("options").at(key).get<std::string>();
    return "";
}

}  // namespace

TEST_CASE("cli: solve --cache reuses the matrix after a target edit, recomputes for a changed scene or a corrupt file") {
    const fs::path dir = fs::temp_directory_path() / ("ilp_cli_cache_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    // A copy of the demo flat (so that an edited scene can be made) and two goals.
    fs::copy_file(demo_file("apartment.obj"), dir / "apartment.obj");
    fs::copy_file(demo_file("apartment.mtl"), dir / "apartment.mtl");
    const std::string scene = (dir / "apartment.obj").string();
    nlohmann::json goal = nlohmann::json::parse(text_of(demo_file("apartment-goal.json")));
    { std::ofstream(dir / "goal.json") << goal.dump(2); }
    goal["regions"][0]["target"] = 400;  // living floor 300 -> 400 lx
    { std::ofstream(dir / "goal-400.json") << goal.dump(2); }
    const std::string scene_before = text_of(scene), goal_before = text_of((dir / "goal.json").string());

    const CacheRun first = solve_cached(dir, scene, (dir / "goal.json").string(), "1");
    REQUIRE(first.status == 0);
    CHECK(first.err.find("contribution matrix computed") != std::string::npos);
    CHECK(fs::exists(dir / "cache" / "manifest.json"));
    CHECK(fs::exists(dir / "cache" / "contributions.bin"));
    CHECK(option(first.design, "matrix_reused") == "false");

    const CacheRun edited = solve_cached(dir, scene, (dir / "goal-400.json").string(), "2");
    REQUIRE(edited.status == 0);
    CHECK(edited.err.find("contribution matrix reused") != std::string::npos);
    CHECK(edited.err.find("warm start") != std::string::npos);
    CHECK(option(edited.design, "matrix_reused") == "true");
    CHECK(edited.design.at("sensor_count") == first.design.at("sensor_count"));
    // Brighter living room: more light in all.
    double flux_first = 0, flux_edited = 0;
    for (const auto& l : first.design.at("lights")) flux_first += l.at("flux")[1].get<double>();
    for (const auto& l : edited.design.at("lights")) flux_edited += l.at("flux")[1].get<double>();
    CHECK(flux_edited > flux_first);

    // A changed scene file (one more comment line: the same geometry, other bytes) recomputes.
    { std::ofstream(scene, std::ios::app) << "# edited\n"; }
    const CacheRun rescened = solve_cached(dir, scene, (dir / "goal-400.json").string(), "3");
    REQUIRE(rescened.status == 0);
    CHECK(rescened.err.find("scene file 1 changed") != std::string::npos);
    CHECK(rescened.err.find("contribution matrix computed") != std::string::npos);

    // A corrupt matrix: a warning naming the file, the matrix computed again, the cache rewritten.
    {
        std::fstream io(dir / "cache" / "contributions.bin", std::ios::in | std::ios::out | std::ios::binary);
        io.seekp(4096);
        io.put('\x55');
        io.put('\x7f');
    }
    const CacheRun corrupt = solve_cached(dir, scene, (dir / "goal-400.json").string(), "4");
    REQUIRE(corrupt.status == 0);
    CHECK(corrupt.err.find("warning") != std::string::npos);
    CHECK(corrupt.err.find("contributions.bin") != std::string::npos);
    CHECK(corrupt.err.find("contribution matrix computed") != std::string::npos);
    const CacheRun healed = solve_cached(dir, scene, (dir / "goal.json").string(), "5");
    REQUIRE(healed.status == 0);
    CHECK_MESSAGE(healed.err.find("contribution matrix reused") != std::string::npos, healed.err);

    // The goal file was never written.
    CHECK(text_of((dir / "goal.json").string()) == goal_before);
    CHECK(text_of(scene) == scene_before + "# edited\n");
    // A luminaire goal is refused with --cache.
    CHECK(ilp::test::run_ilp("solve --scene " + demo_file("apartment.obj") + " --goal " +
                                 demo_file("apartment-luminaires.json") + " --gi off --cache " + (dir / "c2").string(),
                             "/dev/null", (dir / "err-lum.txt").string()) != 0);
    CHECK(text_of((dir / "err-lum.txt").string()).find("--cache") != std::string::npos);
    fs::remove_all(dir);
}
