// The benchmark behind the paper's Table 1, shared by bench_table (the full run) and the CTest
// smoke test: for one scene and goal, one estimator, one sensor set, one candidate set and one
// contribution matrix, run every method and recompute every design's error through the
// estimator. Goal files are bench/goals/<scene>-<goal>.json; <scene> is a folder name of
// ../shared/scenes, or "apartment" for demo/apartment.obj (the goal parser knows nothing of
// scenes, so the file name carries it). A ground_truth goal runs twice: with `direct` and with
// `pathtrace` (bounces=2, fewer sensors, candidates and samples: GI matrices cost ~50x more).
// A goal with "luminaires" runs once, with `direct`, through solve_luminaires (the only method
// that knows fixtures): its row reports lights, installed W and W/m^2, error and CPU time, and
// for a ground truth whether the count, the types and the fluxes came back.
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/reachability.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "solver/baselines/baselines.hpp"
#include "solver/baselines/method_dispatch.hpp"

namespace ilp::bench {

struct BenchSettings {
    int sensors = 500;           // paper scale
    size_t cells = 20000;        // the library default (CandidateOptions::target_count)
    int gi_sensors = 200;        // pathtrace rows
    size_t gi_cells = 4000;
    int gi_samples = 16;
    int gi_bounces = 2;
    unsigned threads = 0;        // solver threads (0 = all cores)
};

struct ProblemSpec {
    std::string scene_key, scene_path, goal_name, goal_path;
    std::string estimator = "direct";
    EstimatorOptions estimator_options;
    int sensors = 500;
    size_t cells = 10000;
};

struct MethodRun {
    std::string method;              // as run; "name@k" = the same method at the coverage solver's count
    bool ok = false;
    std::string failure;
    double error = 0, recheck = 0;   // reported, and design_error recomputed here
    size_t lights = 0;
    double seconds = 0;              // the design's "total" (matrix excluded: shared by all)
    double cpu_seconds = 0;          // process CPU time of the call (all threads): wall time on a
                                     // shared machine says little, CPU time says what it cost
    std::vector<StageTiming> stages;
    std::string note;
    LightDesign design;
};

// A luminaire goal's one run (solve_luminaires) and, for a ground truth, what came back.
struct LuminaireRun {
    bool ok = false;
    std::string failure;
    double error = 0, recheck = 0, cpu_seconds = 0, seconds = 0;
    size_t lights = 0;
    double installed_watts = 0, watts_per_m2 = 0;
    std::string schedule;        // "downlight 6, spot 4"
    std::string truth_schedule;  // the same for the true lights (ground truth only)
    bool count_ok = false, types_ok = false;  // each true light's nearest answer has its type
    double worst_flux = 0;       // relative, over the true lights (nearest answer)
    double worst_position = 0;   // scene units
    bool within_ratings = false; // every light in [0, flux_max] (and >= flux_min when on)
};

struct ProblemResult {
    ProblemSpec spec;
    bool skipped = false;
    std::string reason;
    size_t sensors = 0, candidates = 0, truth_lights = 0;
    double setup_seconds = 0, matrix_seconds = 0;
    std::vector<MethodRun> runs;
    bool luminaires = false;  // a luminaire goal: `lum` holds its run, `runs` is empty
    LuminaireRun lum;
};

inline const std::vector<std::string>& all_methods() {
    // hld at the two ends of the paper's weak-light range (5 %, its office comparison; 1 %):
    // "varied between 1% and 5% in order to achieve the optimal results".
    static const std::vector<std::string> m = {"coverage", "hld", "hld-1%", "nnls-threshold", "greedy", "greedy+refine"};
    return m;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline double cpu_seconds_now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The scene file for a scene key, or "" when it is absent.
inline std::string scene_path_for(const std::string& key, const std::string& source_dir,
                                  const std::string& shared_dir) {
    namespace fs = std::filesystem;
    if (key == "apartment") {
        fs::path p = fs::path(source_dir) / "demo" / "apartment.obj";
        return fs::exists(p) ? p.string() : "";
    }
    fs::path dir = fs::path(shared_dir) / key;
    if (!fs::is_directory(dir)) return "";
    std::vector<std::string> objs;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".obj") objs.push_back(e.path().string());
    std::sort(objs.begin(), objs.end());
    return objs.empty() ? "" : objs.front();
}

// Every goal file in `goals_dir`, sorted, as problems; absent scenes are reported in `messages`.
inline std::vector<ProblemSpec> discover_problems(const std::string& goals_dir, const std::string& source_dir,
                                                  const std::string& shared_dir, const BenchSettings& s,
                                                  std::vector<std::string>& messages) {
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(goals_dir))
        if (e.path().extension() == ".json") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    std::vector<ProblemSpec> out;
    for (const std::string& f : files) {
        const std::string stem = fs::path(f).stem().string();
        const size_t dash = stem.rfind('-');
        if (dash == std::string::npos) {
            messages.push_back(f + ": not named <scene>-<goal>.json, ignored");
            continue;
        }
        ProblemSpec p;
        p.scene_key = stem.substr(0, dash);
        p.goal_name = stem.substr(dash + 1);
        p.goal_path = f;
        p.scene_path = scene_path_for(p.scene_key, source_dir, shared_dir);
        if (p.scene_path.empty()) {
            messages.push_back("scene '" + p.scene_key + "' not found (looked in " + shared_dir +
                               "): skipping " + fs::path(f).filename().string());
            continue;
        }
        p.sensors = s.sensors;
        p.cells = s.cells;
        const Goal g = Goal::load(f);
        if (g.kind == GoalKind::Requirements) continue;  // bench_table's requirement rows (requirements_rows.hpp)
        if (g.kind == GoalKind::GroundTruth && g.luminaires.empty()) {
            ProblemSpec gi = p;
            p.goal_name += " (direct)";
            out.push_back(p);
            gi.goal_name += " (GI)";
            gi.estimator = "pathtrace";
            gi.estimator_options = {{"bounces", std::to_string(s.gi_bounces)},
                                    {"samples", std::to_string(s.gi_samples)},
                                    {"seed", "1"}};
            gi.sensors = s.gi_sensors;
            gi.cells = s.gi_cells;
            out.push_back(gi);
        } else {
            out.push_back(p);
        }
    }
    return out;
}

// About `wanted` candidates after filtering (the paper's N_L): the library's rule, the same
// `ilp solve --candidates` uses (CandidateSet::build_admissible).
inline CandidateSet build_candidates(const Scene& scene, const SensorSet& sensors, size_t wanted) {
    return CandidateSet::build_admissible(scene, sensors, CandidateOptions{}, wanted);
}

inline std::string schedule_text(const std::vector<std::string>& names, const std::vector<size_t>& counts) {
    std::string s;
    for (size_t t = 0; t < names.size(); ++t)
        if (counts[t] > 0) s += (s.empty() ? "" : ", ") + names[t] + " " + std::to_string(counts[t]);
    return s.empty() ? "none" : s;
}

// A luminaire goal: its sensors as `ilp solve` draws them (mount positions admissible), the
// true lights' targets through their profiles, then solve_luminaires with the library's
// options and the spec's candidate count per type.
inline void run_luminaire_problem(ProblemResult& r, const Scene& scene, Goal& goal, RadianceEstimator& est,
                                  std::chrono::steady_clock::time_point t0, std::FILE* log) {
    r.luminaires = true;
    const Vec3 up = scene.up();
    CandidateOptions placement = apply_placement(CandidateOptions{}, goal.placement);  // the goal's own, as `ilp solve`
    placement.target_count = r.spec.cells;
    ReachableSensors reach = sample_reachable_sensors(scene, goal, placement);
    if (reach.space.valid()) placement.space = reach.space;  // as `ilp solve` passes it on
    SensorSet sensors = std::move(reach.sensors);
    if (goal.kind == GoalKind::GroundTruth) apply_ground_truth(goal, est, sensors, &up);
    r.sensors = sensors.size();
    r.setup_seconds = seconds_since(t0);
    LuminaireRun& run = r.lum;
    try {
        SolveOptions o;
        const double c0 = cpu_seconds_now();
        LightDesign d = solve_luminaires(scene, sensors, goal.luminaires, placement, ColumnSource(est, sensors), o);
        run.cpu_seconds = cpu_seconds_now() - c0;
        fill_watts_per_m2(d, scene, goal);
        r.candidates = d.candidate_count;
        for (const StageTiming& st : d.timings) {
            if (st.stage == "total") run.seconds = st.seconds;
            if (st.stage == "luminaire columns") r.matrix_seconds = st.seconds;
        }
        run.ok = true;
        run.error = d.error;
        run.recheck = design_error(sensors, d.lights, goal.luminaires, ColumnSource(est, sensors));
        run.lights = d.lights.size();
        run.installed_watts = d.installed_watts;
        run.watts_per_m2 = d.watts_per_m2;
        std::vector<std::string> names;
        std::vector<size_t> counts(goal.luminaires.size(), 0), truth(goal.luminaires.size(), 0);
        for (const Luminaire& l : goal.luminaires) names.push_back(l.name);
        run.within_ratings = true;
        for (const Light& l : d.lights) {
            const int t = find_luminaire(goal.luminaires, l.luminaire);
            if (t >= 0) ++counts[size_t(t)];
            const Luminaire& lu = goal.luminaires[size_t(std::max(t, 0))];
            const double f = std::max({double(l.flux.r), double(l.flux.g), double(l.flux.b)});
            run.within_ratings = run.within_ratings && t >= 0 && f <= lu.flux_max * (1 + 1e-6) &&
                                 (lu.flux_min <= 0 || f >= lu.flux_min * (1 - 1e-6));
        }
        run.schedule = schedule_text(names, counts);
        if (goal.kind == GoalKind::GroundTruth) {
            run.types_ok = true;
            for (const GroundTruthLight& g : goal.lights) {
                if (g.luminaire >= 0) ++truth[size_t(g.luminaire)];
                const Light* best = nullptr;
                for (const Light& l : d.lights)
                    if (!best || length(l.position - g.position) < length(best->position - g.position)) best = &l;
                if (!best) {
                    run.types_ok = false;
                    continue;
                }
                run.types_ok = run.types_ok && g.luminaire >= 0 && best->luminaire == names[size_t(g.luminaire)];
                run.worst_position = std::max(run.worst_position, double(length(best->position - g.position)));
                for (int c = 0; c < 3; ++c)
                    if (g.flux[c] > 0)
                        run.worst_flux = std::max(run.worst_flux, std::fabs(double(best->flux[c]) - g.flux[c]) / g.flux[c]);
            }
            run.truth_schedule = schedule_text(names, truth);
            run.count_ok = d.lights.size() == goal.lights.size() && counts == truth;
        }
    } catch (const Error& e) {
        run.failure = e.what();
    }
    if (log) {
        if (run.ok)
            std::fprintf(log, "# %s / %s (luminaires): %zu sensors, %zu candidates: %zu lights (%s), %.1f W, %.3f W/m^2, "
                              "%.3f %% (recheck %.3f %%), cpu %.2f s\n",
                         r.spec.scene_key.c_str(), r.spec.goal_name.c_str(), r.sensors, r.candidates, run.lights,
                         run.schedule.c_str(), run.installed_watts, run.watts_per_m2, run.error, run.recheck,
                         run.cpu_seconds);
        else
            std::fprintf(log, "# %s / %s (luminaires) failed: %s\n", r.spec.scene_key.c_str(), r.spec.goal_name.c_str(),
                         run.failure.c_str());
        std::fflush(log);
    }
}

inline ProblemResult run_problem(const PluginRegistry& registry, const ProblemSpec& spec,
                                 const std::vector<std::string>& methods, const BenchSettings& settings,
                                 std::FILE* log = nullptr, bool equal_count_rows = true) {
    ProblemResult r;
    r.spec = spec;
    auto log_run = [&](const MethodRun& run) {
        if (!log) return;
        if (run.ok)
            std::fprintf(log, "#   %-17s %7.2f %% (recheck %7.2f %%)  %3zu lights  %7.2f s  cpu %7.2f s\n",
                         run.method.c_str(), run.error, run.recheck, run.lights, run.seconds, run.cpu_seconds);
        else
            std::fprintf(log, "#   %-17s failed: %s\n", run.method.c_str(), run.failure.c_str());
        std::fflush(log);
    };
    try {
        auto t0 = std::chrono::steady_clock::now();
        Scene scene = Scene::load(spec.scene_path);
        Goal goal = Goal::load(spec.goal_path);
        goal.sensor_count = spec.sensors;
        r.truth_lights = goal.lights.size();
        auto est = registry.create(spec.estimator, spec.estimator_options);
        est->set_scene(scene);
        if (!goal.luminaires.empty()) {
            run_luminaire_problem(r, scene, goal, *est, t0, log);
            return r;
        }
        // As `ilp solve` samples them: goal points no admissible light reaches are drawn again.
        SensorSet sensors = sample_reachable_sensors(scene, goal, CandidateOptions{}).sensors;
        if (goal.kind == GoalKind::GroundTruth) apply_ground_truth(goal, *est, sensors);
        CandidateSet cand = build_candidates(scene, sensors, spec.cells);
        r.sensors = sensors.size();
        r.candidates = cand.size();
        r.setup_seconds = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        ContributionMatrix m = compute_contributions(*est, cand, sensors);
        r.matrix_seconds = seconds_since(t0);
        if (log)
            std::fprintf(log, "# %s / %s (%s): %zu sensors, %zu candidates, setup %.1f s, matrix %.1f s\n",
                         spec.scene_key.c_str(), spec.goal_name.c_str(), spec.estimator.c_str(), r.sensors,
                         r.candidates, r.setup_seconds, r.matrix_seconds);
        auto run_one = [&](const std::string& method, size_t exact, const std::string& label = "") {
            MethodRun run;
            run.method = !label.empty() ? label : exact > 0 ? method + "@k" : method;
            try {
                SolveOptions o;
                o.method = method == "hld-1%" ? "hld" : method;
                o.threads = settings.threads;
                o.exact_lights = exact;
                const double c0 = cpu_seconds_now();
                if (method == "coverage") {
                    run.design = solve(sensors, cand, m, ColumnSource(*est, sensors), o);
                } else if (method == "hld-1%") {
                    o.hld_weak_threshold = 0.01;
                    run.design = solver::solve_baseline(sensors, cand, m, ColumnSource(*est, sensors), o);
                } else {
                    run.design = solver::solve_baseline(sensors, cand, m, ColumnSource(*est, sensors), o);
                }
                run.cpu_seconds = cpu_seconds_now() - c0;
                run.ok = true;
                run.error = run.design.error;
                run.lights = run.design.lights.size();
                run.stages = run.design.timings;
                for (const StageTiming& t : run.design.timings)
                    if (t.stage == "total") run.seconds = t.seconds;
                run.recheck = design_error(sensors, run.design.lights, ColumnSource(*est, sensors));
            } catch (const Error& e) {
                run.failure = e.what();
            }
            log_run(run);
            r.runs.push_back(std::move(run));
        };
        for (const std::string& method : methods) run_one(method, 0);

        // The same budget of lights as the coverage answer, so errors compare at equal counts:
        // nnls-threshold, greedy and greedy+refine re-run with exact_lights = k; HLD (whose count follows its
        // hierarchy) contributes its largest traversed cut with at most k lights.
        const MethodRun* cov = nullptr;
        for (const MethodRun& x : r.runs)
            if (x.method == "coverage" && x.ok) cov = &x;
        if (cov && equal_count_rows) {
            const size_t k = cov->lights;
            std::vector<MethodRun> extra;
            const MethodRun* best_hld = nullptr;  // the better of the two thresholds
            for (const MethodRun& x : r.runs)
                if ((x.method == "hld" || x.method == "hld-1%") && x.ok && (!best_hld || x.error < best_hld->error))
                    best_hld = &x;
            for (const MethodRun& x : r.runs) {
                if (&x != best_hld) continue;
                const CutRecord* best = nullptr;
                for (const CutRecord& c : x.design.cuts)
                    if (c.light_count <= k && !c.annealed_lights.empty()) best = &c;
                MethodRun h;
                h.method = "hld@k";
                if (best) {
                    h.ok = true;
                    h.design = x.design;
                    h.design.lights = best->annealed_lights;
                    h.design.error = design_error(sensors, best->annealed_lights, ColumnSource(*est, sensors));
                    h.error = h.recheck = h.design.error;
                    h.lights = best->annealed_lights.size();
                    h.note = "largest cut with <= k lights of the " + x.method + " run";
                } else {
                    h.failure = "no traversed cut has at most " + std::to_string(k) + " lights";
                }
                log_run(h);
                extra.push_back(std::move(h));
            }
            for (MethodRun& e : extra) r.runs.push_back(std::move(e));
            for (const std::string& method : methods)
                if (method == "nnls-threshold" || method == "greedy" || method == "greedy+refine") run_one(method, k);

            // Before refinement: coverage's annealed cut (its error_before_refine) against greedy at
            // that cut's count, both on the grid.
            // (r.runs has grown since `cov` was taken: look the coverage run up again.)
            const MethodRun* coverage = nullptr;
            for (const MethodRun& x : r.runs)
                if (x.method == "coverage" && x.ok) coverage = &x;
            const CutRecord* grid = nullptr;
            for (const CutRecord& c : coverage->design.cuts)
                if (!c.annealed_lights.empty() && c.annealed_error == coverage->design.error_before_refine) grid = &c;
            if (grid && std::find(methods.begin(), methods.end(), "greedy") != methods.end()) {
                MethodRun g;
                g.method = "coverage (grid)";
                g.ok = true;
                g.design = coverage->design;
                g.design.lights = grid->annealed_lights;
                g.error = g.recheck = design_error(sensors, grid->annealed_lights, ColumnSource(*est, sensors));
                g.design.error = g.error;
                g.lights = grid->annealed_lights.size();
                g.note = "coverage's annealed cut before refinement";
                log_run(g);
                const size_t kg = g.lights;
                r.runs.push_back(std::move(g));
                run_one("greedy", kg, "greedy@k_grid");
            }
        }
    } catch (const Error& e) {
        r.skipped = true;
        r.reason = e.what();
        if (log) std::fprintf(log, "# %s / %s: skipped: %s\n", spec.scene_key.c_str(), spec.goal_name.c_str(), e.what());
    }
    return r;
}

inline std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

inline std::string stage_summary(const std::vector<StageTiming>& stages) {
    std::string s;
    for (const StageTiming& t : stages) {
        if (t.stage == "total") continue;
        if (!s.empty()) s += ", ";
        s += t.stage + " " + fixed(t.seconds, 2);
    }
    return s;
}

// One Markdown table like the paper's Table 1, plus the coverage solver's ratios to each
// baseline (error, lights, time: below 1 means coverage is lower).
inline std::string markdown_table(const std::vector<ProblemResult>& results) {
    std::ostringstream t;
    t << "| scene | goal | estimator | N_s | N_L | matrix s | method | error % | lights | time s | cpu s | "
         "cov/base error | cov/base lights | cov/base time | stages (s) |\n";
    t << "|---|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const ProblemResult& r : results) {
        if (r.luminaires) continue;  // luminaire_table()
        if (r.skipped) {
            t << "| " << r.spec.scene_key << " | " << r.spec.goal_name << " | " << r.spec.estimator
              << " | | | | skipped: " << r.reason << " | | | | | | | | |\n";
            continue;
        }
        const MethodRun* cov = nullptr;
        const MethodRun* cov_grid = nullptr;  // reference of the "@k_grid" rows
        for (const MethodRun& m : r.runs) {
            if (m.method == "coverage" && m.ok) cov = &m;
            if (m.method == "coverage (grid)" && m.ok) cov_grid = &m;
        }
        std::string est = r.spec.estimator;
        for (const auto& kv : r.spec.estimator_options)
            if (kv.first != "seed") est += " " + kv.first + "=" + kv.second;
        std::string goal = r.spec.goal_name;
        if (r.truth_lights > 0) goal += ", " + std::to_string(r.truth_lights) + " true lights";
        for (const MethodRun& m : r.runs) {
            t << "| " << r.spec.scene_key << " | " << goal << " | " << est << " | " << r.sensors << " | "
              << r.candidates << " | " << fixed(r.matrix_seconds, 1) << " | " << m.method << " | ";
            if (!m.ok) {
                t << "failed: " << m.failure << " | | | | | | | |\n";
                continue;
            }
            const bool derived = !m.note.empty();
            t << fixed(m.error, 2) << " | " << m.lights << " | " << (derived ? "-" : fixed(m.seconds, 2)) << " | "
              << (derived ? "-" : fixed(m.cpu_seconds, 2)) << " | ";
            const bool at_grid = m.method.size() > 7 && m.method.compare(m.method.size() - 7, 7, "@k_grid") == 0;
            const MethodRun* ref = at_grid ? cov_grid : cov;
            if (ref && &m != ref && &m != cov_grid) {
                t << (m.error > 0 ? fixed(ref->error / m.error, 2) : "-") << " | "
                  << (m.lights > 0 ? fixed(double(ref->lights) / double(m.lights), 2) : "-") << " | "
                  << (m.seconds > 0 && !derived && !at_grid ? fixed(ref->seconds / m.seconds, 2) : "-") << " | ";
            } else {
                t << "- | - | - | ";
            }
            t << (derived ? m.note : stage_summary(m.stages)) << " |\n";
        }
    }
    return t.str();
}

// The luminaire goals' table: one row per goal (solve_luminaires, `direct`).
inline std::string luminaire_table(const std::vector<ProblemResult>& results) {
    std::ostringstream t;
    t << "| scene | goal | N_s | N_L (all types) | lights | schedule | truth | count, types | worst flux err % | "
         "worst position | within ratings | installed W | W/m^2 | error % | solve s | cpu s |\n";
    t << "|---|---|---:|---:|---:|---|---|---|---:|---:|---|---:|---:|---:|---:|---:|\n";
    for (const ProblemResult& r : results) {
        if (!r.luminaires) continue;
        t << "| " << r.spec.scene_key << " | " << r.spec.goal_name << " | ";
        if (r.skipped || !r.lum.ok) {
            t << "| | | failed: " << (r.skipped ? r.reason : r.lum.failure) << " | | | | | | | | | | | |\n";
            continue;
        }
        const LuminaireRun& m = r.lum;
        const bool truth = !m.truth_schedule.empty();
        t << r.sensors << " | " << r.candidates << " | " << m.lights << " | " << m.schedule << " | "
          << (truth ? m.truth_schedule : "-") << " | "
          << (truth ? std::string(m.count_ok ? "exact" : "NOT exact") + ", " + (m.types_ok ? "right" : "WRONG") : "-") << " | "
          << (truth ? fixed(100 * m.worst_flux, 3) : "-") << " | " << (truth ? fixed(m.worst_position, 4) : "-") << " | "
          << (m.within_ratings ? "yes" : "NO") << " | " << fixed(m.installed_watts, 1) << " | " << fixed(m.watts_per_m2, 3)
          << " | " << fixed(m.error, 3) << " | " << fixed(m.seconds, 2) << " | " << fixed(m.cpu_seconds, 2) << " |\n";
    }
    return t.str();
}

// The two questions the table is for, answered per problem.
inline std::string verdicts(const std::vector<ProblemResult>& results) {
    std::ostringstream t;
    for (const ProblemResult& r : results) {
        if (r.skipped || r.luminaires) continue;
        const MethodRun *cov = nullptr, *hld = nullptr, *hldk = nullptr;
        for (const MethodRun& m : r.runs) {
            if (m.method == "coverage" && m.ok) cov = &m;
            if ((m.method == "hld" || m.method == "hld-1%") && m.ok && (!hld || m.error < hld->error)) hld = &m;
            if (m.method == "hld@k" && m.ok) hldk = &m;
        }
        t << "- " << r.spec.scene_key << " / " << r.spec.goal_name << ": ";
        if (!cov) {
            t << "coverage failed\n";
            continue;
        }
        if (hld)
            t << "coverage vs HLD (" << hld->method << ", the better threshold): error " << fixed(cov->error, 2) << " vs " << fixed(hld->error, 2) << " %, lights "
              << cov->lights << " vs " << hld->lights << " -> "
              << (cov->error < hld->error && cov->lights <= hld->lights ? "ahead (lower error, no more lights)"
                  : cov->error < hld->error                               ? "lower error but more lights"
                                                                         : "NOT ahead on error");
        if (hldk)
            t << "; at <= " << cov->lights << " lights HLD reaches " << fixed(hldk->error, 2) << " % with "
              << hldk->lights << (cov->error < hldk->error ? " (coverage lower)" : " (HLD lower)");
        if (r.truth_lights > 0) {
            const long dk = long(cov->lights) - long(r.truth_lights);
            t << "; truth " << r.truth_lights << " lights: coverage " << cov->lights << " (" << (dk >= 0 ? "+" : "")
              << dk << "), error " << fixed(cov->error, 2) << " %";
            if (r.spec.estimator == "direct")
                t << " -> " << (std::labs(dk) <= 1 && cov->error <= 2.0 ? "recovered (count +-1, error <= 2 %)"
                                                                        : "NOT recovered by that criterion");
        }
        t << "\n";
    }
    return t.str();
}

}  // namespace ilp::bench
