// ilp._core.solve(): the pipeline `ilp solve` runs (cli/solve.cpp), with the same defaults and
// the same checks: the goal file's placement, then the options given here; reachable sensors
// (and the ground truth); candidates; contribution matrix; the solver; the design records every
// option that shaped it. Optionally the design JSON (out=) and the render folder (render=).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <set>

#include <pybind11/stl.h>

#include "bindings.hpp"

namespace ilp::python {

namespace {

// The options, as the Python wrapper passes them (every key present; None = not given).
struct Options {
    py::dict d;
    std::set<std::string> used;
    py::object get(const char* key) {
        used.insert(key);
        if (!d.contains(key)) throw py::value_error(std::string("solve(): missing option ") + key);
        return d[key];
    }
    bool given(const char* key) { return !get(key).is_none(); }
    template <class T> T as(const char* key, T fallback) {
        py::object v = get(key);
        return v.is_none() ? fallback : v.cast<T>();
    }
};

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

size_t count(Options& o, const char* key, size_t fallback, size_t most) {
    const long long v = o.as<long long>(key, static_cast<long long>(fallback));
    if (v < 0 || static_cast<unsigned long long>(v) > most)
        throw py::value_error(std::string(key) + " must lie in 0 .. " + std::to_string(most));
    return size_t(v);
}

// SolveOptions::bound_eps_improv where this libilp has it (set_bound_eps_improv returns false
// where it does not), so the binding follows the library's options without a version check.
template <class T>
auto set_bound_eps_improv(T& o, double v, int) -> decltype(o.bound_eps_improv = v, bool()) {
    o.bound_eps_improv = v;
    return true;
}
template <class T>
bool set_bound_eps_improv(T&, double, long) {
    return false;
}

std::vector<std::string> names(Options& o, const char* key) {
    py::object v = o.get(key);
    if (v.is_none()) return {};
    if (py::isinstance<py::str>(v)) return {v.cast<std::string>()};
    return v.cast<std::vector<std::string>>();
}

std::string joined(const std::vector<std::string>& v) {
    std::string r;
    for (const auto& x : v) r += (r.empty() ? "" : " ") + x;
    return r;
}

}  // namespace

// As cli/solve.cpp's record_options: every option that changes the design.
static void record_options(LightDesign& d, const PyScene& scene, int sensors, long long sensor_seed,
                           const std::string& estimator, const std::vector<std::string>& estimator_options,
                           size_t candidates, const CandidateOptions& placement, bool keep) {
    d.options.emplace_back("scale", number(scene.scale));
    d.options.emplace_back("up", scene.up);
    if (sensors > 0) d.options.emplace_back("sensors", std::to_string(sensors));
    if (sensor_seed >= 0) d.options.emplace_back("sensor_seed", std::to_string(sensor_seed));
    d.options.emplace_back("estimator", estimator);
    d.options.emplace_back("estimator_options", joined(estimator_options));
    d.options.emplace_back("candidates", std::to_string(candidates));
    for (auto& kv : placement_record(placement, keep)) d.options.push_back(std::move(kv));
}

// The design's illuminance at each sensor: sum over lights of flux x unit-flux irradiance.
// Lights that name a luminaire emit through its profile and aim.
static std::vector<Rgb> predicted_illuminance(RadianceEstimator& estimator, const SensorSet& sensors,
                                              const std::vector<Light>& lights,
                                              const std::vector<Luminaire>& luminaires) {
    std::vector<Rgb> out(sensors.size());
    if (sensors.empty()) return out;
    estimator.set_sensors(sensor_points(sensors));
    const bool profiled = uses_luminaires(lights);
    std::vector<LightEmission> emission;
    if (profiled) {
        estimator.set_profiles(luminaire_profiles(luminaires));
        emission = design_emission(lights, luminaires);
    }
    std::vector<float> e(3 * sensors.size());
    for (size_t k = 0; k < lights.size(); ++k) {
        const Light& l = lights[k];
        if (profiled)
            estimator.estimate_emission(&l.position, &emission[k], 1, 0, sensors.size(), e.data(), nullptr);
        else
            estimator.estimate(&l.position, 1, 0, sensors.size(), e.data(), nullptr);
        for (size_t i = 0; i < sensors.size(); ++i)
            for (int c = 0; c < 3; ++c) out[i][c] += l.flux[c] * e[3 * i + size_t(c)];
    }
    return out;
}

static std::shared_ptr<SolveState> solve(const PyScene& scene, const PyGoal& goal_in, const py::dict& options,
                                         const py::object& callback, const py::object& cancel) {
    Options o{options, {}};
    auto st = std::make_shared<SolveState>();
    st->scene = scene.scene;
    st->goal = goal_in.goal;
    st->scene_label = scene.path.empty() ? scene.scene->source() : scene.path;
    st->goal_label = goal_in.path.empty() ? goal_in.goal.source : goal_in.path;

    // Goal overrides (--sensors, --sensor-seed).
    const int sensors = int(count(o, "sensors", 0, size_t(Goal::kMaxSensors)));
    const long long sensor_seed = o.as<long long>("sensor_seed", -1);
    if (sensor_seed < -1) throw py::value_error("sensor_seed must be >= 0 (or -1 / None: as the goal says)");
    if (sensors > 0) st->goal.sensor_count = sensors;
    if (sensor_seed >= 0) st->goal.seed = uint64_t(sensor_seed);

    // Estimator.
    const std::string estimator_name = o.as<std::string>("estimator", "direct");
    std::vector<std::string> estimator_texts;
    EstimatorOptions eopts;
    {
        py::object v = o.get("estimator_options");
        if (py::isinstance<py::dict>(v)) {
            for (auto kv : v.cast<py::dict>()) {
                const std::string key = py::str(kv.first), value = py::str(kv.second);
                if (py::isinstance<py::bool_>(kv.second)) eopts.emplace_back(key, kv.second.cast<bool>() ? "true" : "false");
                else eopts.emplace_back(key, value);
                estimator_texts.push_back(eopts.back().first + "=" + eopts.back().second);
            }
        } else if (!v.is_none()) {
            for (const auto& text : v.cast<std::vector<std::string>>()) {
                eopts.push_back(parse_estimator_option(text));
                estimator_texts.push_back(text);
            }
        }
    }
    const std::vector<std::string> plugin_path = names(o, "plugin_path");

    // Candidates and placement (cli/common.cpp candidate_options): the goal's placement, then ours.
    CandidateOptions copts = apply_placement(CandidateOptions{}, st->goal.placement);
    const double cell = o.as<double>("cell_size", 0.0);
    if (!(cell >= 0) || !std::isfinite(cell)) throw py::value_error("cell_size must be >= 0");
    const size_t candidates = count(o, "candidates", 20000, size_t(1) << 40);
    if (cell == 0 && candidates == 0) throw py::value_error("candidates must be > 0");
    copts.cell_size = float(cell);
    copts.target_count = candidates;
    if (o.given("box")) {
        std::vector<double> b;
        py::object box = o.get("box");
        for (auto item : box) {
            if (py::isinstance<py::sequence>(item) && !py::isinstance<py::str>(item))
                for (auto x : item) b.push_back(x.cast<double>());
            else
                b.push_back(item.cast<double>());
        }
        if (b.size() != 6) throw py::value_error("box needs 6 numbers: (minx, miny, minz, maxx, maxy, maxz) or (min, max)");
        Bounds bb;
        bb.extend({float(b[0]), float(b[1]), float(b[2])});
        bb.extend({float(b[3]), float(b[4]), float(b[5])});
        copts.box = bb;
    }
    auto finite = [&](const char* key) {
        const double v = o.get(key).cast<double>();
        if (!std::isfinite(v)) throw py::value_error(std::string(key) + " must be a finite number");
        return float(v);
    };
    if (o.given("min_distance_geometry")) copts.min_distance_geometry = finite("min_distance_geometry");
    if (o.given("min_distance_goal")) copts.min_distance_goal = finite("min_distance_goal");
    const bool near_given = o.given("near_geometry");
    if (near_given) copts.near_geometry = finite("near_geometry");
    if (o.as<bool>("no_mount", false)) copts.mounting.reset();
    const std::vector<std::string> mount_materials = names(o, "mount_material"), mount_groups = names(o, "mount_group");
    const std::string mount_facing = o.as<std::string>("mount_facing", "");
    if (!mount_materials.empty() || !mount_groups.empty() || !mount_facing.empty()) {
        Selector s;
        s.materials = mount_materials;
        s.groups = mount_groups;
        s.facing = mount_facing;
        copts.mounting = s;
    }
    if (o.given("mount_offset")) copts.mounting_offset = finite("mount_offset");
    if (o.as<bool>("allow_outside", false)) copts.space_options.outside_allowed = true;
    if (copts.near_geometry > 0 && copts.mounting)
        throw py::value_error(near_given ? "near_geometry and a mount (mount_* or the goal's placement) contradict each "
                                           "other: choose one (no_mount=True drops the goal's)"
                                         : "mount_* and the goal's placement.near_geometry contradict each other");
    const bool keep = o.as<bool>("keep_unreachable", false) || st->goal.placement.keep_unreachable.value_or(false);

    // Solver options, with the command line's bounds.
    SolveOptions so;
    so.eps_opt = o.as<double>("eps_opt", so.eps_opt);
    so.eps_improv = o.as<double>("eps_improv", so.eps_improv);
    so.max_lights = count(o, "max_lights", 0, size_t(1) << 40);
    so.exact_lights = count(o, "lights", 0, size_t(1) << 40);
    so.annealing_iterations = count(o, "iterations", so.annealing_iterations, 1000000);
    so.annealing_patience = count(o, "patience", so.annealing_patience, size_t(1) << 40);
    so.mutation_candidates = count(o, "mutation_candidates", so.mutation_candidates, size_t(1) << 40);
    so.bound_ratio = o.as<double>("bound_ratio", so.bound_ratio);
    if (o.given("bound_eps_improv") && !set_bound_eps_improv(so, o.get("bound_eps_improv").cast<double>(), 0))
        throw py::value_error("bound_eps_improv: this libilp has no such solver option");
    so.refine_sweeps = count(o, "sweeps", so.refine_sweeps, 1000);
    so.refine = o.as<bool>("refine", true);
    so.seed = o.as<unsigned long long>("seed", so.seed);
    so.threads = unsigned(count(o, "threads", 0, 1024));
    so.method = o.as<std::string>("method", so.method);
    if (!(so.eps_opt > 0 && so.eps_opt <= 1)) throw py::value_error("eps_opt must be a fraction in (0, 1], e.g. 0.25");
    if (!(so.eps_improv >= 0 && so.eps_improv < 1)) throw py::value_error("eps_improv must be a fraction in [0, 1)");
    if (so.exact_lights > 0 && so.max_lights > 0 && so.exact_lights > so.max_lights)
        throw py::value_error("lights exceeds max_lights");
    if (so.mutation_candidates == 0) throw py::value_error("mutation_candidates must be at least 1");
    // A requirements goal: the LP search (method None or "coverage", as `ilp solve`) or the
    // lumen-method grid; count_tolerance as --count-tolerance.
    RequirementOptions req_options;
    if (st->goal.kind == GoalKind::Requirements) {
        if (so.method != "coverage" && so.method != "lumen-grid")
            throw py::value_error("a requirements goal is solved by the LP search (method None) or method='lumen-grid' "
                                  "(got method='" + so.method + "')");
        req_options.method = so.method == "lumen-grid" ? "lumen-grid" : "lp";
    } else if (so.method == "lumen-grid") {
        throw py::value_error("method='lumen-grid' needs a requirements goal");
    }
    req_options.count_tolerance = o.as<double>("count_tolerance", req_options.count_tolerance);
    if (!(req_options.count_tolerance >= 0) || !std::isfinite(req_options.count_tolerance))
        throw py::value_error("count_tolerance must be a fraction >= 0");
    ContributionOptions cop;
    {
        const double gib = o.as<double>("memory_budget", 8.0);
        if (!(gib > 0) || !std::isfinite(gib)) throw py::value_error("memory_budget must be a positive number of GiB");
        const double bytes = gib * double(size_t(1) << 30);
        cop.memory_budget_bytes = bytes >= 1.8e19 ? size_t(-1) : std::max<size_t>(1, size_t(bytes));
    }
    const std::string out_path = o.as<std::string>("out", "");
    const std::string render_dir = o.as<std::string>("render", "");
    for (auto kv : options)
        if (!o.used.count(py::str(kv.first))) throw py::value_error("solve(): unknown option " + std::string(py::str(kv.first)));

    // Inputs are never outputs; --out inside the --render folder becomes one of its files.
    std::vector<std::string> inputs;
    if (!scene.path.empty()) inputs.push_back(scene.path);
    if (!goal_in.path.empty()) inputs.push_back(goal_in.path);
    for (const auto& f : scene.scene->input_files()) inputs.push_back(f);
    std::string design_in_render;  // file name inside render_dir, or empty
    if (!out_path.empty() && !render_dir.empty()) {
        try {
            design_in_render = design_file_in_outputs(out_path, render_dir, "out", "render folder");
        } catch (const Error& e) {
            throw py::value_error(e.what());
        }
    }
    DesignOutputOptions render_options;
    render_options.protected_inputs = inputs;
    if (!design_in_render.empty()) render_options.extra_files.push_back({design_in_render, ""});
    if (!render_dir.empty()) check_design_outputs(render_dir, render_options);
    if (!out_path.empty() && design_in_render.empty()) check_output_path(out_path, inputs);

    auto work = [&, st](const Progress& progress) {
        const auto t0 = std::chrono::steady_clock::now();
        st->registry = std::make_unique<PluginRegistry>(plugin_path);
        // Inputs are never outputs: the scene, goal and material files, and the plugin files.
        st->inputs = inputs;
        for (const auto& r : st->registry->records()) st->inputs.push_back(r.path);
        render_options.protected_inputs = st->inputs;
        st->estimator = st->registry->create(estimator_name, eopts);
        st->estimator->set_scene(*st->scene);
        const Scene& sc = *st->scene;
        const Goal& goal = st->goal;
        st->reach = sample_reachable_sensors(sc, goal, copts, keep);
        for (size_t r = 0; r < goal.regions.size() && r < st->reach.sampling.regions.size(); ++r) {
            const RegionSampling& rs = st->reach.sampling.regions[r];
            if (rs.unreachable == 0) continue;
            const bool lit = (goal.kind != GoalKind::Regions && goal.kind != GoalKind::Requirements) || goal.regions[r].target.r > 0 ||
                             goal.regions[r].target.g > 0 || goal.regions[r].target.b > 0;
            st->messages.push_back(goal.regions[r].name + ": " + number(100.0 * rs.unreachable_fraction()) +
                                   " % of its area faces no admissible air (inside closed objects)" +
                                   (st->reach.kept_unreachable ? "; those sensors are kept" : "; sensors drawn elsewhere"));
            if (rs.sensors == 0 && lit)
                throw Error(goal.source, 0,
                            goal.regions[r].name + ": no light can reach any of this region (every point drawn faces "
                            "the inside of a closed object); fix the region, or pass keep_unreachable=True");
        }
        if (goal.kind == GoalKind::GroundTruth) apply_ground_truth(goal, *st->estimator, st->reach.sensors);
        const SensorSet& sens = st->reach.sensors;
        if (st->reach.space.valid()) copts.space = st->reach.space;
        progress.check();
        LightDesign d;
        std::string cell_size;  // of the candidate grid (not with luminaires: a grid per type)
        if (goal.kind == GoalKind::Requirements) {
            // A requirements goal, as `ilp solve` does it (ilp::solve_requirements): the least
            // installed power meeting every region, checked at independent sensors (another seed,
            // four times the sensors, per round). The module has no GI re-solve: the light is
            // the estimator's (direct unless a GI estimator is named).
            auto sampler = [&, st](size_t round) {
                st->check_sensors = sample_reachable_sensors(sc, compliance_check_goal(goal, round), copts, keep).sensors;
                return st->check_sensors;
            };
            st->messages.push_back(std::to_string(sens.size()) + " sensors (4x more, freshly drawn each round, check "
                                   "compliance), " + std::to_string(goal.luminaires.size()) +
                                   " luminaire type(s), estimator " + st->estimator->info().name);
            const double setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            st->requirements = solve_requirements(sc, goal, sens, sampler, copts, *st->estimator, req_options, cop, progress);
            d = st->requirements->design;
            fill_watts_per_m2(d, sc, goal);
            d.timings.insert(d.timings.begin(), {"setup", setup_s});
        } else if (!goal.luminaires.empty()) {
            // Luminaires, as `ilp solve` does them: candidates per type on its mount, columns
            // through its profile and aim; rated fluxes, watts and the schedule. (No GI stage in
            // the module yet: direct light, or the estimator chosen.)
            st->messages.push_back(std::to_string(sens.size()) + " sensors, " + std::to_string(goal.luminaires.size()) +
                                   " luminaire type(s), estimator " + st->estimator->info().name);
            const double setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            d = solve_luminaires(sc, sens, goal.luminaires, copts, ColumnSource(*st->estimator, sens), so, cop, progress);
            fill_watts_per_m2(d, sc, goal);
            d.timings.insert(d.timings.begin(), {"setup", setup_s});
        } else {
            const CandidateSet cands = CandidateSet::build_admissible(sc, sens, copts, copts.target_count);
            st->messages.push_back(std::to_string(sens.size()) + " sensors, " + std::to_string(cands.size()) +
                                   " candidates (cell " + number(cands.cell_size()) + "), estimator " +
                                   st->estimator->info().name);
            if (so.exact_lights > cands.size())
                throw Error("lights=" + std::to_string(so.exact_lights) + " exceeds the " + std::to_string(cands.size()) +
                            " candidate positions: ask for fewer lights, or more candidates");
            const auto t_matrix = std::chrono::steady_clock::now();
            const ColumnSource columns(*st->estimator, sens);
            const ContributionMatrix m = compute_contributions(columns, cands, cop, progress);
            const double matrix_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_matrix).count();
            const double setup_s = std::chrono::duration<double>(t_matrix - t0).count();
            d = ilp::solve(sens, cands, m, columns, so, progress);
            d.timings.insert(d.timings.begin(), {{"setup", setup_s}, {"contributions", matrix_s}});
            cell_size = std::to_string(cands.cell_size());
        }
        d.goal_unit = goal.unit;
        d.flux_unit = flux_unit_for(goal.unit);
        d.options.emplace_back("scene", st->scene_label);
        d.options.emplace_back("goal", st->goal_label);
        if (!cell_size.empty()) d.options.emplace_back("cell_size", cell_size);
        {
            const auto& rs = st->reach.sampling.regions;
            if (d.regions.size() < rs.size()) d.regions.resize(rs.size());
            for (size_t r = 0; r < rs.size(); ++r) {
                d.regions[r].region = uint32_t(r);
                d.regions[r].unreachable_fraction = rs[r].unreachable_fraction();
            }
        }
        record_options(d, scene, sensors, sensor_seed, estimator_name, estimator_texts, candidates, copts, keep);
        st->design_json = design_to_json(d);  // refuses a non-finite number, naming it
        st->design = std::move(d);
        if (!out_path.empty() && design_in_render.empty()) write_file_atomic(out_path, st->design_json, st->inputs);
        if (!render_dir.empty()) {
            DesignOutputOptions ro = render_options;
            if (!design_in_render.empty()) ro.extra_files = {{design_in_render, st->design_json}};
            ro.run_description = "ilp.solve(scene=" + st->scene_label + ", goal=" + st->goal_label + ", render=...)";
            ro.progress = progress;
            if (st->reach.space.valid()) ro.space = &st->reach.space;
            const SensorSet& report_sensors = st->requirements ? st->check_sensors : sens;
            const DesignOutputs outs =
                write_design_outputs(render_dir, sc, goal, report_sensors, st->design, *st->estimator, ro);
            st->files = outs.files;
            st->report_text = report_to_text(outs.report);
        }
        st->predicted = predicted_illuminance(*st->estimator, sens, st->design.lights, goal.luminaires);
    };
    run_cancellable(work, callback, cancel);
    return st;
}

void bind_solve(py::module_& m) {
    m.def("solve", &solve, py::arg("scene"), py::arg("goal"), py::arg("options"), py::arg("progress") = py::none(),
          py::arg("cancel") = py::none(),
          "The pipeline of `ilp solve`; `options` holds every key of ilp.solve() (None = not given).");
}

}  // namespace ilp::python
