// A small run of the Table 1 benchmark (bench/table_runner.hpp, which bench_table uses): the demo
// apartment with its 10 known lights, 100 sensors and ~1,200 candidates, all four methods on one
// shared contribution matrix through the real `direct` plugin (and the three baselines again at
// the coverage answer's light count).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "../../bench/requirements_rows.hpp"
#include "../../bench/table_runner.hpp"

TEST_CASE("baselines: benchmark smoke run on the demo apartment produces the table") {
    ilp::PluginRegistry registry({ILP_PLUGIN_DIR}, false, false);
    ilp::bench::BenchSettings s;
    s.sensors = 100;
    s.cells = 1200;
    ilp::bench::ProblemSpec p;
    p.scene_key = "apartment";
    p.scene_path = ilp::bench::scene_path_for("apartment", ILP_SOURCE_DIR, ILP_SHARED_SCENES);
    REQUIRE(!p.scene_path.empty());
    p.goal_name = "truth (direct)";
    p.goal_path = std::string(ILP_SOURCE_DIR) + "/bench/goals/apartment-truth.json";
    p.sensors = s.sensors;
    p.cells = s.cells;

    const ilp::bench::ProblemResult r = ilp::bench::run_problem(registry, p, ilp::bench::all_methods(), s);
    REQUIRE_MESSAGE(!r.skipped, r.reason);
    CHECK(r.sensors == 100);
    CHECK(r.candidates > 500);
    CHECK(r.candidates < 4000);
    CHECK(r.truth_lights == 10);
    // coverage, hld (5 % and 1 %), nnls-threshold, greedy, greedy+refine, then the baselines at
    // the coverage answer's count.
    REQUIRE(r.runs.size() == 12);
    CHECK(r.runs[2].method == "hld-1%");
    CHECK(r.runs[5].method == "greedy+refine");
    CHECK(r.runs[6].method == "hld@k");
    CHECK(r.runs[7].method == "nnls-threshold@k");
    CHECK(r.runs[8].method == "greedy@k");
    CHECK(r.runs[9].method == "greedy+refine@k");
    // ... and before refinement: coverage's annealed cut, greedy at its count.
    CHECK(r.runs[10].method == "coverage (grid)");
    CHECK(r.runs[11].method == "greedy@k_grid");
    CHECK(r.runs[11].lights == r.runs[10].lights);
    CHECK(r.runs[10].error == doctest::Approx(r.runs[0].design.error_before_refine).epsilon(1e-3));
    for (const auto& m : r.runs) {
        INFO(m.method << ": " << m.failure);
        REQUIRE(m.ok);
        const std::string base = m.method == "hld-1%" ? "hld"
                                 : m.method == "coverage (grid)" ? "coverage"
                                                                 : m.method.substr(0, m.method.find('@'));
        CHECK(m.design.method == base);
        CHECK(m.design.estimator == "direct");
        CHECK(m.lights >= 1);
        // The reported error is the one design_error recomputes from the lights.
        CHECK(std::fabs(m.error - m.recheck) <= 1e-3 * std::max(1.0, m.recheck));
        if (m.note.empty()) CHECK(m.seconds > 0);
        if (m.method == "greedy@k_grid")
            CHECK(m.lights == r.runs[10].lights);
        else if (m.method.find("@k") != std::string::npos)
            CHECK(m.lights <= r.runs[0].lights);
        CHECK(m.error < 100.0);
    }
    // How close each method gets is what the table measures (the solver's own tests assert the
    // coverage recovery); here it is only reported.
    WARN(r.runs[0].error < 10.0);

    const std::string table = ilp::bench::markdown_table({r});
    CHECK(table.find("| scene | goal |") == 0);
    for (const char* m : {"| coverage |", "| hld |", "| nnls-threshold |", "| greedy |", "| greedy+refine |"})
        CHECK(table.find(m) != std::string::npos);
    size_t rows = 0;
    for (size_t at = table.find("| apartment |"); at != std::string::npos; at = table.find("| apartment |", at + 1))
        ++rows;
    CHECK(rows == 12);
    CHECK(ilp::bench::verdicts({r}).find("coverage vs HLD") != std::string::npos);
}

TEST_CASE("baselines: benchmark goal files name existing scenes and parse") {
    std::vector<std::string> messages;
    ilp::bench::BenchSettings s;
    const auto problems = ilp::bench::discover_problems(std::string(ILP_SOURCE_DIR) + "/bench/goals", ILP_SOURCE_DIR,
                                                        ILP_SHARED_SCENES, s, messages);
    for (const auto& m : messages) MESSAGE(m);
    // The apartment is in the repository: its uniform, multi-colour and ground-truth goals (the
    // last twice: direct and GI) and its three luminaire goals (once each) are always there.
    size_t apartment = 0;
    for (const auto& p : problems) apartment += p.scene_key == "apartment";
    CHECK(apartment == 7);
    for (const auto& p : problems) {
        INFO(p.goal_path);
        CHECK(ilp::Goal::load(p.goal_path).sensor_count > 0);
        if (p.estimator == "pathtrace") CHECK(p.goal_name.find("(GI)") != std::string::npos);
    }
}

// The luminaire rows: the apartment's ground truth of ceiling downlights and spots (aimed down)
// through solve_luminaires at a small size must come back with its count, types and fluxes.
TEST_CASE("baselines: benchmark luminaire row on the demo apartment recovers its fixtures") {
    ilp::PluginRegistry registry({ILP_PLUGIN_DIR}, false, false);
    ilp::bench::BenchSettings s;
    ilp::bench::ProblemSpec p;
    p.scene_key = "apartment";
    p.scene_path = ilp::bench::scene_path_for("apartment", ILP_SOURCE_DIR, ILP_SHARED_SCENES);
    REQUIRE(!p.scene_path.empty());
    p.goal_name = "lumtruth";
    p.goal_path = std::string(ILP_SOURCE_DIR) + "/bench/goals/apartment-lumtruth.json";
    p.sensors = 200;
    p.cells = 1500;
    const ilp::bench::ProblemResult r = ilp::bench::run_problem(registry, p, ilp::bench::all_methods(), s);
    REQUIRE_MESSAGE(!r.skipped, r.reason);
    REQUIRE(r.luminaires);
    REQUIRE_MESSAGE(r.lum.ok, r.lum.failure);
    MESSAGE("lumtruth: " << r.lum.lights << " lights (" << r.lum.schedule << "; truth " << r.lum.truth_schedule << "), error "
                         << r.lum.error << " %, worst flux " << 100 * r.lum.worst_flux << " %, " << r.lum.installed_watts
                         << " W, " << r.lum.watts_per_m2 << " W/m^2, cpu " << r.lum.cpu_seconds << " s");
    CHECK(r.truth_lights == 10);
    CHECK(r.lum.count_ok);
    CHECK(r.lum.types_ok);
    CHECK(r.lum.within_ratings);
    CHECK(r.lum.worst_flux < 0.01);
    CHECK(r.lum.error < 0.5);
    CHECK(std::fabs(r.lum.error - r.lum.recheck) <= 2e-2 * std::max(1.0, r.lum.recheck));
    CHECK(r.lum.installed_watts > 0);
    CHECK(r.lum.watts_per_m2 > 0);
    const std::string table = ilp::bench::luminaire_table({r});
    CHECK(table.find("| apartment | lumtruth |") != std::string::npos);
    CHECK(table.find("exact, right") != std::string::npos);
    CHECK(ilp::bench::markdown_table({r}).find("| apartment |") == std::string::npos);  // not in Table 1
}

TEST_CASE("baselines: bench_table's requirement rows on the Cornell box (needs ../shared/scenes)") {
    // About 2 CPU s. The shared scenes are not in the repository: without them this test says so
    // and checks nothing else.
    const std::string scene = ilp::bench::scene_path_for("cornell-box", ILP_SOURCE_DIR, ILP_SHARED_SCENES);
    if (scene.empty()) {
        MESSAGE("SKIPPED: the shared scene folder " << ILP_SHARED_SCENES << "/cornell-box is absent");
        return;
    }
    ilp::PluginRegistry registry({ILP_PLUGIN_DIR}, false, false);
    const ilp::bench::RequirementRow row = ilp::bench::run_requirement_brief(
        registry, "cornell-box", scene, std::string(ILP_SOURCE_DIR) + "/bench/goals/cornell-box-requirements.json");
    REQUIRE_MESSAGE(!row.skipped, row.reason);
    REQUIRE(row.runs.size() == 2);
    const auto& lp = row.runs[0];
    const auto& grid = row.runs[1];
    REQUIRE_MESSAGE(lp.ok, lp.failure);
    REQUIRE_MESSAGE(grid.ok, grid.failure);
    MESSAGE("LP " << lp.lights << " lights " << lp.watts << " W compliant " << lp.compliant << "; grid " << grid.lights
                  << " lights " << grid.watts << " W compliant " << grid.compliant);
    CHECK(row.check_sensors == 4 * row.sensors);
    CHECK(lp.compliant);
    CHECK(lp.watts >= lp.relaxation * (1 - 1e-9));
    CHECK(lp.watts < 0.8 * grid.watts);  // at least 20 % fewer watts than the grid
    const std::string table = ilp::bench::requirement_table({row});
    CHECK(table.find("| cornell-box |") != std::string::npos);
}
