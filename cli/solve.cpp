// `ilp solve`: the whole pipeline — scene, goal, estimator, sensors, candidates, contribution
// matrix, the coverage solver — and a result file plus a summary a designer can read.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design_outputs.hpp"
#include "ilp/error.hpp"
#include "ilp/gi_stage.hpp"
#include "ilp/report.hpp"
#include "ilp/output.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/requirements.hpp"
#include "ilp/session.hpp"
#include "ilp/solver.hpp"
#include "ilp/version.hpp"

namespace ilp::cli {

// Every option that changes the design, so that `ilp render` (and a reader) can reproduce it.
static void record_options(LightDesign& d, const SceneArgs& scene, const GoalArgs& goal, const EstimatorArgs& est,
                           const CandidateArgs& cand, const CandidateOptions& placement, bool keep) {
    d.options.emplace_back("scale", option_number(scene.scale));
    d.options.emplace_back("up", scene.up);
    if (goal.sensors > 0) d.options.emplace_back("sensors", std::to_string(goal.sensors));
    if (goal.seed >= 0) d.options.emplace_back("sensor_seed", std::to_string(goal.seed));
    d.options.emplace_back("estimator", est.name);
    std::string eopts;
    for (const auto& e : est.options) eopts += (eopts.empty() ? "" : " ") + e;
    d.options.emplace_back("estimator_options", eopts);
    d.options.emplace_back("candidates", std::to_string(cand.count.value));
    // The placement in force (the goal file's, then the command line's), not only the flags given.
    for (auto& kv : placement_record(placement, keep)) d.options.push_back(std::move(kv));
}

// A scene whose materials came from a material library (OBJ + MTL Kd) has albedo to
// interreflect; PLY, OFF, STL and an OBJ without one carry only the 0.8 placeholder.
static bool scene_has_albedo(const Scene& scene) {
    if (scene.input_files().size() < 2) return false;
    for (const Material& m : scene.materials())
        if (m.albedo.r > 0 || m.albedo.g > 0 || m.albedo.b > 0) return true;
    return false;
}

// FNV-1a of a file's bytes, as 16 hex digits (the cache's fingerprint of a scene file).
static std::string file_fingerprint(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(path, 0, "cannot read (for the --cache fingerprint)");
    uint64_t h = 1469598103934665603ull;
    unsigned char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
        for (size_t i = 0; i < n; ++i) h = (h ^ buf[i]) * 1099511628211ull;
    std::fclose(f);
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
}

// Every input of a run that determines its sensors, candidates and contribution matrix but the
// goal file (whose geometry the session checks itself through the layout of the sensors it
// samples): what a --cache folder must have been made with to be reused.
static std::vector<std::pair<std::string, std::string>> cache_fingerprint(const Scene& scene, const SceneArgs& scene_args,
                                                                          const EstimatorArgs& est,
                                                                          const RadianceEstimator& estimator,
                                                                          const CandidateArgs& cand,
                                                                          const CandidateOptions& placement, bool keep) {
    std::vector<std::pair<std::string, std::string>> fp;
    fp.emplace_back("ilp", ILP_VERSION_STRING);
    const std::vector<std::string>& files = scene.input_files().empty() ? std::vector<std::string>{scene_args.path}
                                                                        : scene.input_files();
    for (size_t k = 0; k < files.size(); ++k)
        fp.emplace_back("scene file " + std::to_string(k + 1),
                        std::filesystem::path(files[k]).filename().string() + " " + file_fingerprint(files[k]));
    fp.emplace_back("scale", option_number(scene_args.scale));
    fp.emplace_back("up", scene_args.up);
    fp.emplace_back("estimator", est.name + " " + estimator.info().version);
    std::string eopts;
    for (const auto& e : est.options) eopts += (eopts.empty() ? "" : " ") + e;
    fp.emplace_back("estimator_options", eopts);
    fp.emplace_back("candidates", std::to_string(cand.count.value));
    std::string place;
    for (const auto& kv : placement_record(placement, keep)) place += kv.first + "=" + kv.second + " ";
    fp.emplace_back("placement", place);
    return fp;
}

static int run_solve(const std::vector<std::string>& args) {
    SceneArgs scene_args;
    GoalArgs goal_args;
    EstimatorArgs est_args;
    CandidateArgs cand_args;
    SolveOptions o;
    std::string out_path, cache_dir;
    std::string render_dir, render_size = "640x480";
    int render_plan_width = 800;
    double memory_budget_gib = 8.0;
    RequirementOptions req_options;
    bool no_refine = false;
    std::string gi_mode = "auto";
    EstimatorArgs gi_args;
    gi_args.name = "pathtrace";
    GiStageOptions gi_options;
    const GiEvaluationSettings gi_defaults;
    Count<size_t> gi_samples{gi_defaults.samples}, gi_bounces{gi_defaults.bounces}, gi_rounds{gi_options.max_rounds},
        gi_refine_samples{0}, gi_light_paths{gi_defaults.light_paths}, gi_light_connections{gi_defaults.light_connections};
    bool record_cuts = false;
    Count<size_t> max_lights{0}, exact_lights{0}, iterations{o.annealing_iterations},
        patience{o.annealing_patience}, mutation{o.mutation_candidates}, sweeps{o.refine_sweeps};
    Count<unsigned long long> seed{o.seed};
    Count<unsigned> threads{0};
    auto shown = [](size_t v) { return std::to_string(v); };
    po::options_description desc("options");
    add_scene_options(desc, scene_args);
    add_goal_options(desc, goal_args);
    add_estimator_options(desc, est_args);
    add_candidate_options(desc, cand_args);
    desc.add_options()
        ("eps-opt", po::value(&o.eps_opt)->default_value(o.eps_opt), "anneal only cuts whose tree error is below this fraction (0.25 = 25 %)")
        ("eps-improv", po::value(&o.eps_improv)->default_value(o.eps_improv), "stop when one more light improves the error by less than this fraction")
        ("max-lights", po::value(&max_lights)->default_value(max_lights, "0"), "never use more lights than this (0: no limit)")
        ("lights", po::value(&exact_lights)->default_value(exact_lights, "0"), "use exactly this many lights (0: let --eps-improv decide)")
        ("iterations", po::value(&iterations)->default_value(iterations, shown(iterations.value)), "simulated-annealing iterations per cut (at most)")
        ("patience", po::value(&patience)->default_value(patience, shown(patience.value)), "stop a cut's annealing after this many iterations without improvement")
        ("mutation-candidates", po::value(&mutation)->default_value(mutation, shown(mutation.value)), "m: a mutation picks among the m best complements")
        ("bound-ratio", po::value(&o.bound_ratio)->default_value(o.bound_ratio, "1.25"), "while the error is above this times the bound (and the bound + 1 point), a light that improves it by --bound-eps-improv is added (0: off, the paper's eps-improv rule alone)")
        ("bound-eps-improv", po::value(&o.bound_eps_improv)->default_value(o.bound_eps_improv, "0.02"), "the relative improvement a light must bring while the error is above --bound-ratio times the bound")
        ("sweeps", po::value(&sweeps)->default_value(sweeps, shown(sweeps.value)), "Nelder-Mead refinement sweeps over the lights")
        ("no-refine", po::bool_switch(&no_refine), "keep the lights on the candidate grid (skip the continuous refinement)")
        ("seed", po::value(&seed)->default_value(seed, std::to_string(seed.value)), "random seed of the annealing (same seed, same design)")
        ("threads", po::value(&threads)->default_value(threads, "0"), "worker threads (0: all cores); results do not depend on it")
        ("gi", po::value(&gi_mode)->default_value("auto"), "interreflection stage: auto (on when --estimator is not given and the scene has materials with albedo), on, off")
        ("gi-estimator", po::value(&gi_args.name)->default_value("pathtrace"), "estimator that evaluates the chosen lights with interreflection")
        ("gi-samples", po::value(&gi_samples)->default_value(gi_samples, shown(gi_samples.value)), "gather paths per sensor for the GI evaluation of the chosen lights (requirements goals: 256 unless given)")
        ("gi-bounces", po::value(&gi_bounces)->default_value(gi_bounces, shown(gi_bounces.value)), "diffuse bounces of the GI evaluation")
        ("gi-light-paths", po::value(&gi_light_paths)->default_value(gi_light_paths, shown(gi_light_paths.value)), "rays from each chosen light whose hits the sensors connect to (the GI estimator's light-side first bounce; 0: off; requirements goals: 1024 unless given)")
        ("gi-light-connections", po::value(&gi_light_connections)->default_value(gi_light_connections, shown(gi_light_connections.value)), "light-path hits each gather vertex below the last bounce connects to, per light (the GI estimator's light-side later bounces; 0: off; only with --gi-light-paths)")
        ("gi-refine-samples", po::value(&gi_refine_samples)->default_value(gi_refine_samples, "0"), "refinement moves lights with direct light plus each light's measured indirect part (0), or with a GI estimate at this many paths, corrected to the full evaluation at each round's start")
        ("gi-rounds", po::value(&gi_rounds)->default_value(gi_rounds, shown(gi_rounds.value)), "at most this many GI evaluations (re-fit, refine, trace again) while the GI error improves")
        ("method", po::value(&o.method)->default_value(o.method), "coverage (the paper's method) or a baseline: hld, nnls-threshold, greedy, greedy+refine (greedy, then coverage's refinement); requirements goals: the LP search (default) or lumen-grid")
        ("hld-weak-threshold", po::value(&o.hld_weak_threshold)->default_value(o.hld_weak_threshold, "0.05"), "hld: prune a sampled light delivering less than this fraction of its level's total (Lin et al.: 0.01-0.05)")
        ("count-tolerance", po::value(&req_options.count_tolerance)->default_value(req_options.count_tolerance, "0.02"), "requirements goals: drop a light while the installed power stays within this fraction above the LP over all candidates (more: fewer lights, more watts)")
        ("positions", po::value(&req_options.positions)->default_value(req_options.positions), "requirements goals: where the LP search's positions and count come from: elimination (the LP over every candidate, lights dropped), coverage (the light tree and a cut search judged by the LP's power), or best (both, the compliant design with the least power kept)")
        ("memory-budget", po::value(&memory_budget_gib)->default_value(8.0, "8"), "refuse a contribution matrix larger than this many GiB")
        ("render", po::value(&render_dir), "also write pictures, plots, glTF, report and sensor clouds into this folder (replaced as a whole)")
        ("render-size", po::value(&render_size)->default_value(render_size), "--render: perspective picture size WxH")
        ("render-plan-width", po::value(&render_plan_width)->default_value(render_plan_width), "--render: plan picture width (height follows the floor plan)")
        ("record-cuts", po::bool_switch(&record_cuts), "also write every cut's lights into the result (large: grows with the square of the light count)")
        ("cache", po::value(&cache_dir), "keep the sensors' contribution matrix and the design in this folder between runs: a later run with the same scene, estimator and placement reuses the matrix and, after an edit of targets or weights, starts from the stored design (docs/design.md, Session)")
        ("out", po::value(&out_path), "write the design as JSON here (atomically; never over an input)");
    auto vm = parse_command_line(args, desc,
                                 "ilp solve --scene S --goal G [--out result.json] [--lights N | --max-lights N] "
                                 "[--eps-opt 0.25] [--eps-improv 0.1] [--seed 1] [candidate and estimator options]");
    if (!vm) return 0;
    o.refine = !no_refine;
    o.seed = seed.value;
    o.max_lights = max_lights.value;
    o.exact_lights = exact_lights.value;
    o.annealing_iterations = iterations.value;
    o.annealing_patience = patience.value;
    o.mutation_candidates = mutation.value;
    o.refine_sweeps = sweeps.value;
    constexpr unsigned kMaxThreads = 1024;
    if (threads.value > kMaxThreads)
        throw UsageError("--threads must lie in 0 .. " + std::to_string(kMaxThreads) + " (0: all cores)");
    o.threads = threads.value;
    // Bounds that keep a typo from running for days (the defaults are 1000 and 6).
    if (o.annealing_iterations > 1000000) throw UsageError("--iterations must lie in 0 .. 1000000");
    if (o.refine_sweeps > 1000) throw UsageError("--sweeps must lie in 0 .. 1000");
    if (!(o.eps_opt > 0 && o.eps_opt <= 1)) throw UsageError("--eps-opt must be a fraction in (0, 1], e.g. 0.25");
    if (!(o.eps_improv >= 0 && o.eps_improv < 1)) throw UsageError("--eps-improv must be a fraction in [0, 1)");
    if (o.exact_lights > 0 && o.max_lights > 0 && o.exact_lights > o.max_lights)
        throw UsageError("--lights exceeds --max-lights");
    if (o.mutation_candidates == 0) throw UsageError("--mutation-candidates must be at least 1");
    if (gi_mode != "auto" && gi_mode != "on" && gi_mode != "off")
        throw UsageError("--gi must be auto, on or off (got '" + gi_mode + "')");
    if (gi_samples.value == 0 || gi_samples.value > 65536) throw UsageError("--gi-samples must lie in 1 .. 65536");
    if (gi_bounces.value == 0 || gi_bounces.value > 8) throw UsageError("--gi-bounces must lie in 1 .. 8");
    if (gi_light_paths.value > (1u << 20)) throw UsageError("--gi-light-paths must lie in 0 .. 1048576");
    if (gi_light_connections.value > 16) throw UsageError("--gi-light-connections must lie in 0 .. 16");
    if (gi_refine_samples.value > 65536) throw UsageError("--gi-refine-samples must lie in 0 .. 65536");
    if (gi_rounds.value == 0 || gi_rounds.value > 100) throw UsageError("--gi-rounds must lie in 1 .. 100");
    gi_options.max_rounds = gi_rounds.value;
    gi_options.threads = o.threads;
    gi_options.refine = o.refine;
    const bool estimator_given = vm->count("estimator") && !(*vm)["estimator"].defaulted();
    if (!(req_options.count_tolerance >= 0 && req_options.count_tolerance <= 10))
        throw UsageError("--count-tolerance must be a fraction in [0, 10], e.g. 0.02");
    if (!(o.hld_weak_threshold >= 0 && o.hld_weak_threshold < 1))
        throw UsageError("--hld-weak-threshold must be a fraction in [0, 1)");
    ContributionOptions copt;
    copt.memory_budget_bytes = memory_budget_bytes(memory_budget_gib);
    const std::vector<std::string> named = {scene_args.path, goal_args.path};
    std::vector<std::string> inputs = run_inputs(named);

    // --out inside the --render folder: the design becomes one of the folder's files, written
    // with the rest of the run (the folder is replaced as a whole, so a design written beside
    // it first would be lost).
    std::string design_in_render;  // file name inside render_dir, or empty
    if (!out_path.empty() && !render_dir.empty()) {
        try {
            design_in_render = design_file_in_outputs(out_path, render_dir, "--out", "--render folder");
        } catch (const Error& e) {
            throw UsageError(e.what());
        }
    }
    DesignOutputOptions render_options;
    parse_picture_size(render_size, "--render-size", render_options.width, render_options.height);
    if (render_plan_width <= 0 || render_plan_width > 16384) throw UsageError("--render-plan-width must be between 1 and 16384");
    render_options.plan_width = render_plan_width;
    if (!render_dir.empty()) {
        render_options.protected_inputs = inputs;
        if (!design_in_render.empty()) render_options.extra_files.push_back({design_in_render, ""});
        check_design_outputs(render_dir, render_options);
    }
    if (!out_path.empty()) {
        // Fail in a second, not after the solve: the path itself, and the names the design records.
        if (design_in_render.empty()) check_output_path(out_path, inputs);
        LightDesign probe;
        probe.options = {{"scene", scene_args.path}, {"goal", goal_args.path}};
        (void)design_to_json(probe);
    }

    const auto t0 = std::chrono::steady_clock::now();
    const Scene scene = load_scene(scene_args);
    const Goal goal = load_goal(goal_args);
    if (!cache_dir.empty()) {
        if (goal.kind == GoalKind::Requirements || goal.kind == GoalKind::GroundTruth || !goal.luminaires.empty())
            throw UsageError("--cache needs a regions or painted goal of point lights (not requirements, a ground "
                             "truth or luminaires)");
        if (o.method != "coverage") throw UsageError("--cache needs --method coverage");
        if (gi_refine_samples.value > 0) throw UsageError("--cache does not take --gi-refine-samples yet");
        if (!render_dir.empty() && std::filesystem::weakly_canonical(render_dir) == std::filesystem::weakly_canonical(cache_dir))
            throw UsageError("--cache and --render name the same folder");
    }
    auto registry = make_registry(est_args);
    // The material libraries and plugin files are inputs too; known only now.
    inputs = run_inputs(named, &scene, registry.get());
    for (const Luminaire& l : goal.luminaires) inputs.push_back(l.photometry_path);
    render_options.protected_inputs = inputs;
    if (!out_path.empty() && design_in_render.empty()) check_output_path(out_path, inputs);
    if (!render_dir.empty()) check_design_outputs(render_dir, render_options);
    auto estimator = make_estimator(est_args, *registry);
    estimator->set_scene(scene);
    CandidateOptions copts = candidate_options(cand_args, *vm, goal);
    // The interreflection stage: on by default where the scene has albedo and the search ran on
    // the default (direct) estimator; `--estimator X` given explicitly keeps X's own light.
    const bool has_albedo = scene_has_albedo(scene);
    const bool requirements = goal.kind == GoalKind::Requirements;
    const bool run_gi = o.method == "coverage" && !requirements &&
                        (gi_mode == "on" || (gi_mode == "auto" && !estimator_given && has_albedo));
    // A requirements goal gets the same default: with interreflection (a GI re-solve of the
    // direct-light design, judged with the GI estimator) where the scene has albedo.
    const bool gi_requirements = requirements && (gi_mode == "on" || (gi_mode == "auto" && !estimator_given && has_albedo));
    const bool use_gi = run_gi || gi_requirements;
    if (gi_mode == "on" && o.method != "coverage" && !requirements)
        throw UsageError("--gi on needs --method coverage (the baselines have no GI stage)");
    if (requirements && o.method != "coverage" && o.method != "lumen-grid")
        throw UsageError("a requirements goal is solved by the LP search (the default) or --method lumen-grid (got --method " +
                         o.method + ")");
    if (!requirements && o.method == "lumen-grid")
        throw UsageError("--method lumen-grid needs a requirements goal");
    std::unique_ptr<RadianceEstimator> gi_estimator;
    GiStageReport gi_report;
    std::string gi_options_note = "refine_samples=0";
    if (gi_requirements) {
        // A requirements GI re-solve traces its lights at the search sensors and at 4x as many
        // check sensors each round: 256 paths per sensor unless asked (docs/requirements.md).
        if ((*vm)["gi-samples"].defaulted()) gi_samples.value = 256;
        if ((*vm)["gi-light-paths"].defaulted()) gi_light_paths.value = 1024;
    }
    if (use_gi) {
        gi_args.plugin_paths = est_args.plugin_paths;
        GiEvaluationSettings gs;
        gs.samples = gi_samples.value;
        gs.bounces = gi_bounces.value;
        gs.light_paths = gi_light_paths.value;
        gs.light_connections = gi_light_connections.value;
        gs.seed = o.seed;
        gs.threads = o.threads;
        gi_args.options.clear();
        for (const auto& [key, value] : gi_evaluation_options(gs)) gi_args.options.push_back(key + "=" + value);
        gi_estimator = make_estimator(gi_args, *registry);
        gi_estimator->set_scene(scene);
    }
    // A ground-truth goal's targets are its lights' illuminance as the design will be judged:
    // with interreflection when the GI stage runs.
    const ReachableSensors reach = make_sensors(scene, goal, run_gi ? gi_estimator.get() : estimator.get(), copts,
                                                keep_unreachable(cand_args, goal));
    const SensorSet& sensors = reach.sensors;
    const CandidateOptions session_placement = copts;  // before the space is known (the session samples again)
    if (reach.space.valid()) copts.space = reach.space;
    Progress progress = progress_bar();
    LightDesign d;
    SensorSet check_sensors;
    RequirementDesign rd;
    if (requirements) {
        // The independent checks: per round another seed and four times the sensors, drawn as the search's.
        const bool keep = keep_unreachable(cand_args, goal);
        auto sampler = [&](size_t round) {
            check_sensors = sample_reachable_sensors(scene, compliance_check_goal(goal, round), copts, keep).sensors;
            return check_sensors;
        };
        std::fprintf(stderr, "%zu sensors (4x more, freshly drawn each round, check compliance), %zu luminaire type(s), estimator %s\n",
                     sensors.size(), goal.luminaires.size(), estimator->info().name.c_str());
        if (req_options.positions != "best" && req_options.positions != "elimination" && req_options.positions != "coverage")
            throw UsageError("--positions must be best, elimination or coverage (got " + req_options.positions + ")");
        RequirementOptions ro = req_options;
        ro.method = o.method == "lumen-grid" ? "lumen-grid" : "lp";
        if (gi_requirements) ro.gi_estimator = gi_estimator.get();
        const auto t_solve = std::chrono::steady_clock::now();
        rd = solve_requirements(scene, goal, sensors, sampler, copts, *estimator, ro, copt, progress);
        d = rd.design;
        fill_watts_per_m2(d, scene, goal);
        d.timings.insert(d.timings.begin(), {"setup", std::chrono::duration<double>(t_solve - t0).count()});
        d.options.emplace_back("scene", scene_args.path);
        d.options.emplace_back("goal", goal_args.path);
    } else if (!goal.luminaires.empty()) {
        // Luminaires: candidates per type (on its mount), columns through its profile and aim.
        std::fprintf(stderr, "%zu sensors, %zu luminaire type(s), estimator %s\n", sensors.size(),
                     goal.luminaires.size(), estimator->info().name.c_str());
        const auto t_solve = std::chrono::steady_clock::now();
        const ColumnSource columns(*estimator, sensors);
        d = solve_luminaires(scene, sensors, goal.luminaires, copts, columns, o, copt, progress);
        fill_watts_per_m2(d, scene, goal);
        if (run_gi)
            gi_report = interreflection_stage_luminaires(sensors, goal.luminaires, columns,
                                                         ColumnSource(*gi_estimator, sensors), d, progress);
        d.goal_unit = goal.unit;
        d.flux_unit = flux_unit_for(goal.unit);
        d.timings.insert(d.timings.begin(),
                         {"setup", std::chrono::duration<double>(t_solve - t0).count()});
        d.options.emplace_back("scene", scene_args.path);
        d.options.emplace_back("goal", goal_args.path);
    } else if (!cache_dir.empty()) {
        // A session (ilp/session.hpp) kept in the cache folder between runs.
        SessionOptions sopts;
        sopts.candidates = session_placement;
        sopts.contribution = copt;
        sopts.keep_unreachable = keep_unreachable(cand_args, goal);
        Session session(std::shared_ptr<const Scene>(&scene, [](const Scene*) {}), *estimator, sopts);
        const auto fingerprint = cache_fingerprint(scene, scene_args, est_args, *estimator, cand_args, session_placement,
                                                   sopts.keep_unreachable);
        std::string why;
        try {
            if (!session.load(cache_dir, fingerprint, &why))
                std::fprintf(stderr, "cache %s: %s: computing the contribution matrix\n", cache_dir.c_str(), why.c_str());
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            std::fprintf(stderr, "warning: the cache is unusable: %s; computing the contribution matrix again (the "
                         "cache is rewritten)\n", e.what());
        }
        d = session.solve(goal, o, progress);
        const SessionReport& sr = session.last_report();
        const CandidateSet& candidates = session.candidates();
        std::fprintf(stderr, "%zu sensors, %zu candidates (cell %.3g), estimator %s\n", sensors.size(),
                     candidates.size(), candidates.cell_size(), estimator->info().name.c_str());
        std::fprintf(stderr, "cache %s: contribution matrix %s; %s\n", cache_dir.c_str(),
                     sr.matrix_reused ? "reused (no estimator call)" : "computed",
                     sr.warm_kept   ? ("warm start from the cached design kept (error " +
                                     std::to_string(sr.warm_error).substr(0, 5) + " %, accepted up to " +
                                     std::to_string(sr.accept_error).substr(0, 5) + " %)").c_str()
                     : sr.warm_started ? ("warm start tried (error " + std::to_string(sr.warm_error).substr(0, 5) +
                                          " %), then the cold search (" + std::to_string(sr.cold_error).substr(0, 5) + " %)").c_str()
                                       : "cold search");
        // (Why nothing was loaded was said above.)
        if (!sr.reason.empty() && sr.reason != "no contribution matrix yet")
            std::fprintf(stderr, "cache %s: %s\n", cache_dir.c_str(), sr.reason.c_str());
        if (o.exact_lights > candidates.size())
            throw UsageError("--lights " + std::to_string(o.exact_lights) + " exceeds the " +
                             std::to_string(candidates.size()) + " candidate positions");
        const ColumnSource columns(*estimator, sensors);
        if (run_gi)
            gi_report = interreflection_stage(sensors, candidates, session.contributions(), columns,
                                              ColumnSource(*gi_estimator, sensors), gi_options, d, progress);
        d.goal_unit = goal.unit;
        d.flux_unit = flux_unit_for(goal.unit);
        d.timings.front().seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() -
                                     sr.seconds - (run_gi ? gi_report.seconds : 0.0);
        d.options.emplace_back("scene", scene_args.path);
        d.options.emplace_back("goal", goal_args.path);
        d.options.emplace_back("cell_size", std::to_string(candidates.cell_size()));
        session.save(cache_dir, fingerprint, inputs);
    } else {
        const CandidateSet candidates = CandidateSet::build_admissible(scene, sensors, copts, copts.target_count);
        std::fprintf(stderr, "%zu sensors, %zu candidates (cell %.3g), estimator %s\n", sensors.size(),
                     candidates.size(), candidates.cell_size(), estimator->info().name.c_str());
        if (o.exact_lights > candidates.size())
            throw UsageError("--lights " + std::to_string(o.exact_lights) + " exceeds the " +
                             std::to_string(candidates.size()) +
                             " candidate positions: ask for fewer lights, or more candidates (--candidates, --cell-size)");
        const auto t_matrix = std::chrono::steady_clock::now();
        const ColumnSource columns(*estimator, sensors);
        const ContributionMatrix m = compute_contributions(columns, candidates, copt, progress);
        const double matrix_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_matrix).count();
        const double setup_s = std::chrono::duration<double>(t_matrix - t0).count();

        d = solve(sensors, candidates, m, columns, o, progress);
        if (run_gi) {
            std::unique_ptr<RadianceEstimator> gi_refine;
            if (gi_refine_samples.value > 0) {
                EstimatorArgs r = gi_args;
                for (std::string& opt : r.options)
                    if (opt.rfind("samples=", 0) == 0) opt = "samples=" + std::to_string(gi_refine_samples.value);
                gi_refine = make_estimator(r, *registry);
                gi_refine->set_scene(scene);
                gi_options_note = "refine_samples=" + std::to_string(gi_refine_samples.value);
            }
            std::optional<ColumnSource> refine_columns;
            if (gi_refine) refine_columns.emplace(*gi_refine, sensors);
            gi_report = interreflection_stage(sensors, candidates, m, columns, ColumnSource(*gi_estimator, sensors),
                                              gi_options, d, progress, refine_columns ? &*refine_columns : nullptr);
        }
        d.goal_unit = goal.unit;
        d.flux_unit = flux_unit_for(goal.unit);
        d.timings.insert(d.timings.begin(), {{"setup", setup_s}, {"contributions", matrix_s}});
        d.options.emplace_back("scene", scene_args.path);
        d.options.emplace_back("goal", goal_args.path);
        d.options.emplace_back("cell_size", std::to_string(candidates.cell_size()));
    }
    if (run_gi) {
        // "total" stays the last row: the whole solve, GI stage included.
        for (StageTiming& t : d.timings)
            if (t.stage == "total") t.seconds += gi_report.seconds;
        std::stable_partition(d.timings.begin(), d.timings.end(), [](const StageTiming& t) { return t.stage != "total"; });
    }
    RadianceEstimator& evaluator = use_gi ? *gi_estimator : *estimator;
    record_reachability(d, reach);
    record_options(d, scene_args, goal_args, est_args, cand_args, copts, keep_unreachable(cand_args, goal));
    d.options.emplace_back("gi", use_gi ? "true" : "false");
    if (use_gi) {
        // `ilp render` evaluates the design with this estimator (what the error was measured with).
        std::string gopts;
        for (const auto& e : gi_args.options) gopts += (gopts.empty() ? "" : " ") + e;
        d.options.emplace_back("gi_estimator", gi_args.name);
        d.options.emplace_back("gi_estimator_options", gopts);
        d.options.emplace_back("gi_refine_samples", gi_options_note.substr(gi_options_note.find('=') + 1));
    }
    // design_to_json refuses a non-finite number, naming it: before any output or summary. Without
    // an output nothing records the options (whose names need not be UTF-8 then).
    std::string design_text;
    if (!out_path.empty() || !render_dir.empty()) {
        DesignJsonOptions json_options;
        json_options.cut_lights = record_cuts;
        design_text = design_to_json(d, json_options);
    } else {
        LightDesign unrecorded = d;
        unrecorded.options.clear();
        (void)design_to_json(unrecorded);
    }
    if (!out_path.empty() && design_in_render.empty()) write_file_atomic(out_path, design_text, inputs);

    if (run_gi) {
        std::printf("\n%zu lights, error %.2f %% with interreflection (%s, %zu paths per sensor, %zu bounces), "
                    "%zu sensors, %zu candidates, |P_initial| = %zu\n",
                    d.lights.size(), d.error, gi_args.name.c_str(), gi_samples.value, gi_bounces.value, d.sensor_count,
                    d.candidate_count, d.initial_light_count);
        std::printf("GI stage: the design searched on %s light (error %.2f %% there) would give %.2f %% once built "
                    "(with interreflection); after %zu GI round(s) %.2f %%; the lights' interreflected light "
                    "makes the total %.2fx their direct light\n",
                    estimator->info().name.c_str(), gi_report.direct_error, gi_report.direct_design_gi_error,
                    gi_report.rounds, gi_report.gi_error, gi_report.gi_direct_ratio);
        std::string rounds;
        for (double e : gi_report.round_errors) rounds += (rounds.empty() ? "" : ", ") + std::to_string(e).substr(0, 5) + " %";
        std::printf("GI error after each round's flux re-fit: %s\n", rounds.c_str());
    } else if (requirements) {
        const ComplianceReport& c = rd.check;
        char relaxation[96] = "the lumen-method grid";
        if (o.method != "lumen-grid")
            std::snprintf(relaxation, sizeof relaxation, "LP over all %zu candidates: %.1f", d.candidate_count,
                          rd.relaxation_power);
        const bool gi_light = rd.gi || (estimator->info().capabilities & ILP_CAP_GLOBAL_ILLUMINATION) != 0;
        std::string light_text = gi_light ? "illuminance with interreflection" : "direct light only (no interreflection)";
        if (rd.gi)
            light_text += " (GI: " + gi_args.name + ", " + std::to_string(gi_samples.value) + " paths per sensor, " +
                          std::to_string(gi_bounces.value) + " bounces)";
        else if (!gi_light)
            light_text += has_albedo ? ": the built room is brighter (--gi on designs with interreflection)"
                                     : ": the scene has no material albedo";
        std::printf("\n%zu lights, %s %.1f %s (%s), %s at %zu independent sensors (%zu round(s)%s); %s\n",
                    d.lights.size(), goal.luminaires.empty() ? "total flux" : "installed", rd.power,
                    goal.luminaires.empty() ? d.flux_unit.c_str() : "W", relaxation,
                    c.compliant ? "compliant" : "NOT compliant", c.sensors, rd.rounds,
                    rd.gi && o.method != "lumen-grid" ? (" + " + std::to_string(rd.gi_rounds) + " GI").c_str() : "",
                    light_text.c_str());
        if (rd.gi && o.method != "lumen-grid")
            std::printf("the direct-light design before the GI re-solve: %zu lights, %.1f %s, %s on direct light\n",
                        rd.direct_lights, rd.direct_power, goal.luminaires.empty() ? d.flux_unit.c_str() : "W",
                        rd.direct_check.compliant ? "compliant" : "NOT compliant");
        auto table = [](const ComplianceReport& cr) {
        std::printf("  %-16s %9s %9s %9s %7s %7s %9s %9s  %s\n", "region", "Em req", "Em", "Emin", "U0 req", "U0",
                    "max req", "max", "result");
        for (const RegionCompliance& g : cr.regions) {
            char em[32], u0[32], mx[32];
            std::snprintf(em, sizeof em, g.required.dark ? "dark" : "%.1f", g.required.maintained);
            std::snprintf(u0, sizeof u0, g.required.uniformity > 0 ? "%.2f" : "-", g.required.uniformity);
            if (g.required.dark) std::snprintf(mx, sizeof mx, "%.1f", cr.dark_level);
            else if (g.required.max) std::snprintf(mx, sizeof mx, "%.1f", *g.required.max);
            else std::snprintf(mx, sizeof mx, "-");
            std::printf("  %-16s %9s %9.1f %9.1f %7s %7.2f %9s %9.1f  %s\n", g.name.c_str(), em, g.maintained, g.min, u0,
                        g.uniformity, mx, g.max, g.compliant ? "pass" : ("FAIL: " + g.failure).c_str());
        }
        };
        table(c);
        for (const std::string& n : rd.notes) std::printf("  %s\n", n.c_str());
    } else {
        const bool gi_estimator_used =
            (estimator->info().capabilities & ILP_CAP_GLOBAL_ILLUMINATION) != 0;
        std::printf("\n%zu lights, error %.2f %% (%.2f %% before refinement), %zu sensors, %zu candidates, "
                    "|P_initial| = %zu\n",
                    d.lights.size(), d.error, d.error_before_refine, d.sensor_count, d.candidate_count,
                    d.initial_light_count);
        if (gi_estimator_used)
            std::printf("illuminance with interreflection (estimator %s)\n", estimator->info().name.c_str());
        else
            std::printf("direct light only (no interreflection)%s\n",
                        has_albedo ? ": the built design will be brighter (--gi on accounts for it)"
                                   : ": the scene has no material albedo");
    }
    if (d.bound_error >= 0 && run_gi)
        std::printf("bound %.2f %% on direct light: the error of NNLS over all %zu admissible candidates' direct "
                    "light (not comparable with the GI error above)\n", d.bound_error, d.candidate_count);
    else if (d.bound_error >= 0)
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
        std::printf("  %-3zu %10.3f %10.3f %10.3f   %12.4g %12.4g %12.4g", k + 1, l.position.x, l.position.y,
                    l.position.z, l.flux.r, l.flux.g, l.flux.b);
        if (!l.luminaire.empty())
            std::printf("   %s at %.1f %% (%.2f W)", l.luminaire.c_str(), 100.0 * l.dimming, l.watts);
        std::printf("\n");
    }
    if (!d.schedule.empty()) {
        std::printf("\n  %-16s %6s %10s\n", "luminaire", "count", "watts");
        for (const ScheduleRow& r : d.schedule)
            std::printf("  %-16s %6zu %10.1f\n", r.luminaire.c_str(), r.count, r.watts);
        std::printf("  installed %.1f W, %.2f W/m^2 of the goal's area\n", d.installed_watts, d.watts_per_m2);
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
        if (!design_in_render.empty()) render_options.extra_files = {{design_in_render, design_text}};
        render_options.run_description = "ilp solve --scene " + scene_args.path + " --goal " + goal_args.path;
        render_options.progress = progress;
        if (reach.space.valid()) render_options.space = &reach.space;
        // GI pictures at a few paths per pixel (the report's sensors get the stage's paths).
        std::unique_ptr<RadianceEstimator> picture_estimator;
        if (use_gi) {
            picture_estimator = make_estimator(gi_picture_args(gi_args), *registry);
            picture_estimator->set_scene(scene);
            render_options.picture_estimator = picture_estimator.get();
        }
        // A requirements goal's report is its compliance at the independent check sensors.
        const DesignOutputs outputs = write_design_outputs(render_dir, scene, goal, requirements ? check_sensors : sensors,
                                                           d, evaluator, render_options);
        std::printf("\n%s", report_to_text(outputs.report).c_str());
        std::printf("\nwrote %zu files into %s (%.1f s)\n", outputs.files.size(), render_dir.c_str(),
                    outputs.seconds);
    }
    if (!out_path.empty()) std::printf("\nwrote %s\n", out_path.c_str());
    return 0;
}

ILP_CLI_COMMAND("solve", "find the lights (number, position, RGB flux) that best produce the goal", run_solve);

}  // namespace ilp::cli
