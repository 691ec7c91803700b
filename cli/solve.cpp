// `ilp solve`: the whole pipeline — scene, goal, estimator, sensors, candidates, contribution
// matrix, the coverage solver — and a result file plus a summary a designer can read.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design_outputs.hpp"
#include "ilp/report.hpp"
#include "ilp/output.hpp"
#include "ilp/solver.hpp"

namespace ilp::cli {

static int run_solve(const std::vector<std::string>& args) {
    SceneArgs scene_args;
    GoalArgs goal_args;
    EstimatorArgs est_args;
    CandidateArgs cand_args;
    SolveOptions o;
    std::string out_path;
    std::string render_dir;
    double memory_budget_gib = 8.0;
    bool no_refine = false;
    unsigned long long seed = o.seed;
    po::options_description desc("options");
    add_scene_options(desc, scene_args);
    add_goal_options(desc, goal_args);
    add_estimator_options(desc, est_args);
    add_candidate_options(desc, cand_args);
    desc.add_options()
        ("eps-opt", po::value(&o.eps_opt)->default_value(o.eps_opt), "anneal only cuts whose tree error is below this fraction (0.25 = 25 %)")
        ("eps-improv", po::value(&o.eps_improv)->default_value(o.eps_improv), "stop when one more light improves the error by less than this fraction")
        ("max-lights", po::value(&o.max_lights)->default_value(0), "never use more lights than this (0: no limit)")
        ("lights", po::value(&o.exact_lights)->default_value(0), "use exactly this many lights (0: let --eps-improv decide)")
        ("iterations", po::value(&o.annealing_iterations)->default_value(o.annealing_iterations), "simulated-annealing iterations per cut (at most)")
        ("patience", po::value(&o.annealing_patience)->default_value(o.annealing_patience), "stop a cut's annealing after this many iterations without improvement")
        ("mutation-candidates", po::value(&o.mutation_candidates)->default_value(o.mutation_candidates), "m: a mutation picks among the m best complements")
        ("bound-ratio", po::value(&o.bound_ratio)->default_value(o.bound_ratio, "1.25"), "while the error is above this times the bound (and the bound + 1 point), a light that improves it by 2 % is added (0: off, the paper's eps-improv rule alone)")
        ("sweeps", po::value(&o.refine_sweeps)->default_value(o.refine_sweeps), "Nelder-Mead refinement sweeps over the lights")
        ("no-refine", po::bool_switch(&no_refine), "keep the lights on the candidate grid (skip the continuous refinement)")
        ("seed", po::value(&seed)->default_value(seed), "random seed of the annealing (same seed, same design)")
        ("threads", po::value(&o.threads)->default_value(0), "worker threads (0: all cores); results do not depend on it")
        ("method", po::value(&o.method)->default_value(o.method), "coverage (the paper's method) or a baseline: hld, nnls-threshold, greedy")
        ("memory-budget", po::value(&memory_budget_gib)->default_value(8.0, "8"), "refuse a contribution matrix larger than this many GiB")
        ("render", po::value(&render_dir), "also write pictures, plots, glTF, report and sensor clouds into this folder")
        ("out", po::value(&out_path), "write the design as JSON here (atomically; never over an input)");
    auto vm = parse_command_line(args, desc,
                                 "ilp solve --scene S --goal G [--out result.json] [--lights N | --max-lights N] "
                                 "[--eps-opt 0.25] [--eps-improv 0.1] [--seed 1] [candidate and estimator options]");
    if (!vm) return 0;
    o.refine = !no_refine;
    o.seed = seed;
    if (!(o.eps_opt > 0 && o.eps_opt <= 1)) throw UsageError("--eps-opt must be a fraction in (0, 1], e.g. 0.25");
    if (!(o.eps_improv >= 0 && o.eps_improv < 1)) throw UsageError("--eps-improv must be a fraction in [0, 1)");
    if (o.exact_lights > 0 && o.max_lights > 0 && o.exact_lights > o.max_lights)
        throw UsageError("--lights exceeds --max-lights");
    if (o.mutation_candidates == 0) throw UsageError("--mutation-candidates must be at least 1");
    std::vector<std::string> inputs = {scene_args.path, goal_args.path};
    if (!out_path.empty()) {
        // Fail in a second, not after the solve: the path itself, and the names the design records.
        check_output_path(out_path, inputs);
        LightDesign probe;
        probe.options = {{"scene", scene_args.path}, {"goal", goal_args.path}};
        (void)design_to_json(probe);
    }

    const auto t0 = std::chrono::steady_clock::now();
    const Scene scene = load_scene(scene_args);
    const Goal goal = load_goal(goal_args);
    auto registry = make_registry(est_args);
    auto estimator = make_estimator(est_args, *registry);
    estimator->set_scene(scene);
    CandidateOptions copts = candidate_options(cand_args, *vm, goal);
    const ReachableSensors reach = make_sensors(scene, goal, estimator.get(), copts, keep_unreachable(cand_args, goal));
    const SensorSet& sensors = reach.sensors;
    if (reach.space.valid()) copts.space = reach.space;
    const CandidateSet candidates = CandidateSet::build(scene, sensors, copts);
    std::fprintf(stderr, "%zu sensors, %zu candidates (cell %.3g), estimator %s\n", sensors.size(),
                 candidates.size(), candidates.cell_size(), estimator->info().name.c_str());
    Progress progress = progress_bar();
    const auto t_matrix = std::chrono::steady_clock::now();
    if (!(memory_budget_gib > 0)) throw UsageError("--memory-budget must be positive");
    ContributionOptions copt;
    copt.memory_budget_bytes = static_cast<size_t>(memory_budget_gib * double(size_t(1) << 30));
    const ContributionMatrix m = compute_contributions(*estimator, candidates, sensors, copt, progress);
    const double matrix_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_matrix).count();
    const double setup_s = std::chrono::duration<double>(t_matrix - t0).count();

    LightDesign d = solve(sensors, candidates, m, *estimator, o, progress);
    d.goal_unit = goal.unit;
    d.flux_unit = flux_unit_for(goal.unit);
    d.timings.insert(d.timings.begin(), {{"setup", setup_s}, {"contributions", matrix_s}});
    d.options.emplace_back("scene", scene_args.path);
    d.options.emplace_back("goal", goal_args.path);
    d.options.emplace_back("cell_size", std::to_string(candidates.cell_size()));
    record_reachability(d, reach);
    if (!out_path.empty()) write_design_json(out_path, d, inputs);

    std::printf("\n%zu lights, error %.2f %% (%.2f %% before refinement), %zu sensors, %zu candidates, "
                "|P_initial| = %zu\n",
                d.lights.size(), d.error, d.error_before_refine, d.sensor_count, d.candidate_count,
                d.initial_light_count);
    if (d.bound_error >= 0)
        std::printf("bound %.2f %%: the error of NNLS over all %zu admissible candidates (every light allowed); "
                    "the design is at %.2fx the bound\n",
                    d.bound_error, d.candidate_count, d.bound_error > 0 ? d.error / d.bound_error : 0.0);
    for (size_t r = 0; r < d.regions.size() && r < goal.regions.size(); ++r)
        if (d.regions[r].unreachable_fraction > 0)
            std::printf("  %s: %.1f %% of its area no admissible light reaches (region bound %s)\n",
                        goal.regions[r].name.c_str(), 100.0 * d.regions[r].unreachable_fraction,
                        d.regions[r].bound_error >= 0 ? (std::to_string(d.regions[r].bound_error).substr(0, 5) + " %").c_str()
                                                      : "n/a");
    std::printf("\n");
    std::printf("  %-3s %10s %10s %10s   %12s %12s %12s  (flux in %s)\n", "#", "x", "y", "z", "red", "green",
                "blue", d.flux_unit.c_str());
    for (size_t k = 0; k < d.lights.size(); ++k) {
        const Light& l = d.lights[k];
        std::printf("  %-3zu %10.3f %10.3f %10.3f   %12.4g %12.4g %12.4g\n", k + 1, l.position.x, l.position.y,
                    l.position.z, l.flux.r, l.flux.g, l.flux.b);
    }
    size_t last_annealed = 0;
    for (const CutRecord& c : d.cuts)
        if (c.annealed_error >= 0) last_annealed = c.light_count;
    std::printf("\n  %-7s %12s %14s\n", "lights", "tree error", "annealed error");
    for (const CutRecord& c : d.cuts) {
        if (c.light_count > std::max<size_t>(last_annealed + 2, 12)) break;
        if (c.annealed_error >= 0)
            std::printf("  %-7zu %11.2f%% %13.2f%%%s\n", c.light_count, c.tree_error, c.annealed_error,
                        c.light_count == d.lights.size() ? "  <" : "");
        else
            std::printf("  %-7zu %11.2f%% %14s\n", c.light_count, c.tree_error, "skipped");
    }
    std::printf("\n  %-14s %9s\n", "stage", "seconds");
    for (const StageTiming& t : d.timings) std::printf("  %-14s %9.3f\n", t.stage.c_str(), t.seconds);
    if (!render_dir.empty()) {
        DesignOutputOptions render_options;
        render_options.protected_inputs = inputs;
        render_options.progress = progress;
        if (reach.space.valid()) render_options.space = &reach.space;
        const DesignOutputs outputs =
            write_design_outputs(render_dir, scene, goal, sensors, d, *estimator, render_options);
        std::printf("\n%s", report_to_text(outputs.report).c_str());
        std::printf("\nwrote %zu files into %s (%.1f s)\n", outputs.files.size(), render_dir.c_str(),
                    outputs.seconds);
    }
    if (!out_path.empty()) std::printf("\nwrote %s\n", out_path.c_str());
    return 0;
}

ILP_CLI_COMMAND("solve", "find the lights (number, position, RGB flux) that best produce the goal", run_solve);

}  // namespace ilp::cli
