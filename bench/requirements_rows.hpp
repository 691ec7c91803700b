// bench_table's requirement rows: for every requirements brief (bench/goals/<scene>-requirements.json
// and demo/apartment-requirements.json), the LP search against the lumen-method grid
// (`--method lumen-grid`), both direct light, on the same sensors and candidates as `ilp solve`
// draws them: installed W, luminaire count, compliance at the independent (4x, fresh) sensors,
// process CPU seconds.
#pragma once
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/reachability.hpp"
#include "ilp/requirements.hpp"
#include "ilp/scene.hpp"
#include "table_runner.hpp"

namespace ilp::bench {

struct RequirementRun {
    std::string method;
    bool ok = false;
    std::string failure;
    size_t lights = 0;
    double watts = 0, relaxation = 0, cpu_seconds = 0;
    bool compliant = false;
    std::string failing;  // the failing regions' verdicts
    std::string positions;  // the LP search's route kept
    std::vector<RequirementRoute> routes;  // the LP search's routes (elimination, coverage)
};

struct RequirementRow {
    std::string scene_key, goal_path;
    bool skipped = false;
    std::string reason;
    size_t sensors = 0, check_sensors = 0, candidates = 0;
    std::vector<RequirementRun> runs;  // lp, lumen-grid
};

inline RequirementRow run_requirement_brief(const PluginRegistry& registry, const std::string& scene_key,
                                            const std::string& scene_path, const std::string& goal_path,
                                            std::FILE* log = nullptr) {
    RequirementRow row;
    row.scene_key = scene_key;
    row.goal_path = goal_path;
    try {
        const Scene scene = Scene::load(scene_path);
        const Goal goal = Goal::load(goal_path);
        if (goal.kind != GoalKind::Requirements) throw Error(goal_path, 0, "not a requirements goal");
        auto est = registry.create("direct", {});
        est->set_scene(scene);
        CandidateOptions co = apply_placement(CandidateOptions{}, goal.placement);
        co.target_count = 20000;  // `ilp solve`'s default
        const SensorSet sensors = sample_reachable_sensors(scene, goal, co).sensors;
        row.sensors = sensors.size();
        // As `ilp solve` draws them: per round another seed and four times the sensors.
        auto sampler = [&](size_t round) {
            return sample_reachable_sensors(scene, compliance_check_goal(goal, round), co).sensors;
        };
        for (const char* method : {"lp", "lumen-grid"}) {
            RequirementRun run;
            run.method = method;
            try {
                RequirementOptions o;
                o.method = method;
                const double c0 = cpu_seconds_now();
                const RequirementDesign d = solve_requirements(scene, goal, sensors, sampler, co, *est, o);
                run.cpu_seconds = cpu_seconds_now() - c0;
                run.ok = true;
                run.lights = d.design.lights.size();
                run.watts = d.power;
                run.relaxation = d.relaxation_power;
                run.compliant = d.check.compliant;
                row.check_sensors = d.check.sensors;
                run.positions = d.positions;
                run.routes = d.routes;
                row.candidates = d.design.candidate_count;
                for (const RegionCompliance& c : d.check.regions)
                    if (!c.compliant) run.failing += (run.failing.empty() ? "" : "; ") + c.name + ": " + c.failure;
            } catch (const Error& e) {
                run.failure = e.what();
            }
            if (log) {
                if (run.ok)
                    std::fprintf(log, "#   %-10s %4zu lights %9.1f W  %s  cpu %6.1f s %s\n", method, run.lights, run.watts,
                                 run.compliant ? "compliant" : "NOT compliant", run.cpu_seconds, run.positions.c_str());
                else
                    std::fprintf(log, "#   %-10s failed: %s\n", method, run.failure.c_str());
                std::fflush(log);
            }
            row.runs.push_back(run);
        }
    } catch (const Error& e) {
        row.skipped = true;
        row.reason = e.what();
    }
    return row;
}

inline std::string requirement_table(const std::vector<RequirementRow>& rows) {
    std::ostringstream t;
    t << "| scene | brief | sensors (check) | candidates | LP search: lights, W, compliant | routes: elimination / "
         "coverage (kept) | lumen grid: lights, W, compliant | W saved | CPU s (LP / grid) |\n"
         "|---|---|---|---|---|---|---|---|---|\n";
    for (const RequirementRow& r : rows) {
        const std::string brief = std::filesystem::path(r.goal_path).filename().string();
        if (r.skipped) {
            t << "| " << r.scene_key << " | " << brief << " | skipped: " << r.reason << " | | | | | | |\n";
            continue;
        }
        auto cell = [](const RequirementRun& x) -> std::string {
            if (!x.ok) return "failed: " + x.failure;
            return std::to_string(x.lights) + ", " + fixed(x.watts, 1) + " W, " + (x.compliant ? "yes" : "**no**");
        };
        const RequirementRun& lp = r.runs[0];
        const RequirementRun& grid = r.runs[1];
        std::string saved = "-";
        if (lp.ok && grid.ok && grid.watts > 0) saved = fixed(100.0 * (1 - lp.watts / grid.watts), 1) + " %";
        std::string routes;
        for (const RequirementRoute& x : lp.routes)
            routes += (routes.empty() ? "" : " / ") +
                      (x.found ? std::to_string(x.lights) + ", " + fixed(x.power, 1) + " W" + (x.compliant ? "" : " **no**")
                               : std::string("none"));
        if (!lp.positions.empty()) routes += " (" + lp.positions + ")";
        t << "| " << r.scene_key << " | " << brief << " | " << r.sensors << " (" << r.check_sensors << ") | "
          << r.candidates << " | " << cell(lp) << " | " << routes << " | " << cell(grid) << " | " << saved << " | "
          << fixed(lp.cpu_seconds, 1) << " / " << fixed(grid.cpu_seconds, 1) << " |\n";
    }
    for (const RequirementRow& r : rows)
        for (const RequirementRun& x : r.runs)
            if (x.ok && !x.compliant)
                t << "- " << r.scene_key << " / " << x.method << " not compliant: " << x.failing << "\n";
    return t.str();
}

}  // namespace ilp::bench
