// bench_truth: the ground-truth acceptance check (issue #7) with its diagnosis. For every
// bench/goals/<scene>-truth.json (direct estimator), the coverage solver runs once with the
// library defaults, and the run is taken apart stage by stage against the known lights:
//   - the candidate set: distance from each true light to its nearest candidate, and the
//     on-grid oracle (those nearest candidates, NNLS-fitted), before and after refinement;
//   - every cut: tree error, annealed error (the traversal's view of the light count);
//   - the answer: error, light count vs the true count, and each true light's nearest design light.
// Pass/fail is the issue's: count within +-1 and error <= 2 %.
//
// usage: bench_truth [--only TEXT] [--sensors N] [--cells N] [--quiet] [--sweep] [--compare] [--gi] [--goal truth|uniform|multicolour]
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "solver/least_squares_system.hpp"
#include "solver/light_configuration.hpp"
#include "solver/refine.hpp"
#include "table_runner.hpp"

using namespace ilp;

int main(int argc, char** argv) {
    bench::BenchSettings s;
    std::string only;
    bool quiet = false;
    bool sweep = false;
    bool compare = false;
    bool gi = false;               // the GI rows: pathtrace, as bench_table runs them          // also solve without refine_search (the stage before it)
    std::string goal_kind = "truth";  // or uniform / multicolour: solver rows only, no oracle  // also solve at every exact light count 1 .. true + 3 (diagnosis)
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::cerr << "bench_truth: " << a << " needs a value\n";
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--only") only = value();
        else if (a == "--sensors") s.sensors = std::atoi(value().c_str());
        else if (a == "--cells") s.cells = size_t(std::atol(value().c_str()));
        else if (a == "--quiet") quiet = true;
        else if (a == "--sweep") sweep = true;
        else if (a == "--compare") compare = true;
        else if (a == "--gi") gi = true;
        else if (a == "--goal") goal_kind = value();
        else {
            std::cerr << "usage: bench_truth [--only TEXT] [--sensors N] [--cells N] [--quiet] [--sweep] [--compare] [--gi] [--goal truth|uniform|multicolour]\n";
            return 2;
        }
    }
    const std::string src = ILP_SOURCE_DIR, shared = ILP_SHARED_SCENES;
    std::vector<std::string> messages;
    std::vector<bench::ProblemSpec> problems = bench::discover_problems(src + "/bench/goals", src, shared, s, messages);
    for (const std::string& m : messages)
        if (m.find("truth") != std::string::npos) std::printf("# %s\n", m.c_str());
    PluginRegistry registry;
    std::string summary = std::string("| scene | true lights | lights | error % | pass | solve CPU s |") +
                          (compare ? " before: lights | error % | CPU s |\n|---|---|---|---|---|---|---|---|---|\n"
                                   : "\n|---|---|---|---|---|---|\n");
    for (const bench::ProblemSpec& spec : problems) {
        const bool truth = goal_kind == "truth";
        if (spec.goal_name != (truth ? std::string(gi ? "truth (GI)" : "truth (direct)") : goal_kind)) continue;
        if (!only.empty() && spec.scene_key.find(only) == std::string::npos) continue;
        Scene scene = Scene::load(spec.scene_path);
        Goal goal = Goal::load(spec.goal_path);
        goal.sensor_count = spec.sensors;
        auto est = registry.create(spec.estimator, spec.estimator_options);
        est->set_scene(scene);
        // As `ilp solve` samples them: goal points no admissible light reaches are drawn again.
        SensorSet sensors = sample_reachable_sensors(scene, goal, CandidateOptions{}).sensors;
        if (truth) apply_ground_truth(goal, *est, sensors);
        const double c_setup = bench::cpu_seconds_now();
        CandidateSet cand = bench::build_candidates(scene, sensors, spec.cells);
        const double setup_cpu = bench::cpu_seconds_now() - c_setup;
        ContributionMatrix m = compute_contributions(*est, cand, sensors);
        std::printf("\n## %s: %zu sensors, %zu candidates (cell %.3f), candidates CPU %.1f s\n", spec.scene_key.c_str(),
                    sensors.size(), cand.size(), double(cand.cell_size()), setup_cpu);

        solver::LeastSquaresSystem sys(m, sensors, 0);
        solver::RefineOptions ro;
        ro.sweeps = SolveOptions{}.refine_sweeps;
        if (truth) {
        // The candidate set against the truth.
        std::vector<uint32_t> oracle;
        for (const GroundTruthLight& t : goal.lights) {
            size_t best = 0;
            float bd = INFINITY;
            for (size_t j = 0; j < cand.size(); ++j) {
                float d = length(cand.positions()[j] - t.position);
                if (d < bd) bd = d, best = j;
            }
            oracle.push_back(uint32_t(best));
            if (!quiet)
                std::printf("#   true (%6.2f %6.2f %6.2f) flux %7.0f: admissible %d, nearest candidate %.3f away\n",
                            double(t.position.x), double(t.position.y), double(t.position.z), double(t.flux.r),
                            int(cand.admissible(t.position)), double(bd));
        }
        std::sort(oracle.begin(), oracle.end());
        oracle.erase(std::unique(oracle.begin(), oracle.end()), oracle.end());
        solver::LightConfiguration oc = solver::fit_configuration(sys, oracle);
        solver::RefineResult orr = solver::refine_positions(sys, cand, ColumnSource(*est, sensors), oc, ro);
        std::printf("# oracle (nearest candidates): %zu lights, on grid %.2f %%, refined %.2f %% (%zu lights)\n",
                    oc.lights.size(), oc.error, orr.error, orr.lights.size());

        }
        SolveOptions o;
        const double c0 = bench::cpu_seconds_now();
        LightDesign d = solve(sensors, cand, m, ColumnSource(*est, sensors), o);
        const double cpu = bench::cpu_seconds_now() - c0;
        std::printf("# P_initial %zu lights\n", d.initial_light_count);
        if (!quiet)
            for (const CutRecord& c : d.cuts)
                if (c.light_count <= 2 * goal.lights.size() + 4)
                    std::printf("#   cut %2zu: tree %7.2f %%  annealed %7.2f %%\n", c.light_count, c.tree_error,
                                c.annealed_error);
        size_t chosen = 0;
        for (const CutRecord& c : d.cuts)
            if (c.annealed_error >= 0 && std::abs(c.annealed_error - d.error_before_refine) < 1e-9) chosen = c.light_count;
        std::printf("# chosen cut %zu: %.2f %% before refinement; final %.2f %% with %zu lights (true %zu), solve CPU %.1f s\n",
                    chosen, d.error_before_refine, d.error, d.lights.size(), goal.lights.size(), cpu);
        if (!quiet) {
            for (const StageTiming& t : d.timings) std::printf("#   %s %.2f s\n", t.stage.c_str(), t.seconds);
            for (const GroundTruthLight& t : goal.lights) {
                float bd = INFINITY;
                for (const Light& l : d.lights) bd = std::min(bd, length(l.position - t.position));
                std::printf("#   true (%6.2f %6.2f %6.2f): nearest design light %.3f away\n", double(t.position.x),
                            double(t.position.y), double(t.position.z), double(bd));
            }
            for (const Light& l : d.lights)
                std::printf("#   design (%6.2f %6.2f %6.2f) flux %8.1f\n", double(l.position.x), double(l.position.y),
                            double(l.position.z), double(l.flux.r));
        }
        if (sweep && !d.lights.empty()) {
            // Does the refinement stop short? Refine the answer again, a few times.
            const ColumnSource columns(*est, sensors);
            solver::PlacedLights pl;
            for (const Light& l : d.lights) {
                std::vector<float> col(3 * sensors.size());
                Vec3 p = l.position;
                columns.columns(&p, 1, col.data());
                pl.add(p, -1, col);
            }
            for (int r = 0; r < 3; ++r) {
                solver::RefineResult rr = solver::refine_placed(sys, cand, columns, pl, ro);
                std::printf("#   re-refine %d: %.3f %% (%zu lights, sweeps:", r + 1, rr.error, rr.lights.size());
                for (double e : rr.sweep_errors) std::printf(" %.3f", e);
                std::printf(")\n");
                pl = rr.placed;
            }
        }
        if (sweep)
            for (size_t k = 1; k <= goal.lights.size() + 3; ++k) {
                SolveOptions ok;
                ok.exact_lights = k;
                LightDesign dk = solve(sensors, cand, m, ColumnSource(*est, sensors), ok);
                std::printf("#   exact %2zu: annealed %6.2f %%, refined %6.2f %% (%zu lights)\n", k,
                            dk.error_before_refine, dk.error, dk.lights.size());
                if (k == goal.lights.size() && !quiet) {
                    for (const Light& l : dk.lights)
                        std::printf("#     (%6.2f %6.2f %6.2f) flux %8.1f\n", double(l.position.x), double(l.position.y),
                                    double(l.position.z), double(l.flux.r));
                    for (const CutRecord& c : dk.cuts)
                        if (c.light_count == k)
                            for (const Light& l : c.annealed_lights)
                                std::printf("#     annealed (%6.2f %6.2f %6.2f) flux %8.1f\n", double(l.position.x),
                                            double(l.position.y), double(l.position.z), double(l.flux.r));
                }
                std::fflush(stdout);
            }
        const long diff = long(d.lights.size()) - long(goal.lights.size());
        const bool pass = truth && std::labs(diff) <= 1 && d.error <= 2.0;
        char row[256];
        std::string before;
        if (compare) {
            SolveOptions ob;
            ob.refine_search = false;
            const double cb = bench::cpu_seconds_now();
            LightDesign db = solve(sensors, cand, m, ColumnSource(*est, sensors), ob);
            const double cpub = bench::cpu_seconds_now() - cb;
            std::snprintf(row, sizeof row, " %zu | %.2f | %.1f |", db.lights.size(), db.error, cpub);
            before = row;
        }
        std::snprintf(row, sizeof row, "| %s | %zu | %zu | %.2f | %s | %.1f |", spec.scene_key.c_str(),
                      goal.lights.size(), d.lights.size(), d.error, pass ? "yes" : "NO", cpu);
        summary += row + before + "\n";
        std::fflush(stdout);
    }
    std::printf("\n%s", summary.c_str());
    return 0;
}
