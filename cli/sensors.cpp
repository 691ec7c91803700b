// `ilp sensors`: where the goal puts its measurement points, and what it asks for there.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "ilp/output.hpp"

namespace ilp::cli {

static const char* kind_name(GoalKind k) {
    switch (k) {
        case GoalKind::Regions: return "regions";
        case GoalKind::Painted: return "painted";
        case GoalKind::GroundTruth: return "ground_truth";
        case GoalKind::Requirements: return "requirements";
    }
    return "?";
}

static int run_sensors(const std::vector<std::string>& args) {
    SceneArgs scene_args;
    GoalArgs goal_args;
    EstimatorArgs est_args;
    CandidateArgs cand_args;
    std::string out_path;
    po::options_description desc("options");
    add_scene_options(desc, scene_args);
    add_goal_options(desc, goal_args);
    add_estimator_options(desc, est_args);
    add_candidate_options(desc, cand_args);
    desc.add_options()("out", po::value(&out_path), "write the sensors as a coloured PLY point set (colour = target)");
    auto vm = parse_command_line(args, desc,
                                 "ilp sensors --scene S --goal G [--out sensors.ply] [--estimator E]");
    if (!vm) return 0;
    if (!out_path.empty()) check_output_path(out_path, run_inputs({scene_args.path, goal_args.path}));

    const Scene scene = load_scene(scene_args);
    if (!out_path.empty()) check_output_path(out_path, run_inputs({scene_args.path, goal_args.path}, &scene));
    const Goal goal = load_goal(goal_args);
    // Only ground-truth targets need light transport; other goals never load a plugin.
    std::unique_ptr<PluginRegistry> registry;
    std::unique_ptr<RadianceEstimator> estimator;
    if (goal.kind == GoalKind::GroundTruth) {
        registry = make_registry(est_args);
        estimator = make_estimator(est_args, *registry);
        estimator->set_scene(scene);
        if (!out_path.empty())
            check_output_path(out_path, run_inputs({scene_args.path, goal_args.path}, &scene, registry.get()));
    }
    const auto t0 = std::chrono::steady_clock::now();
    const ReachableSensors reach = make_sensors(scene, goal, estimator.get(), candidate_options(cand_args, *vm, goal),
                                                keep_unreachable(cand_args, goal));
    const SensorSet& sensors = reach.sensors;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::printf("scene: %s (%zu triangles)\n", scene.source().c_str(), scene.triangle_count());
    std::printf("goal:  %s (%s, targets in %s%s%s)\n", goal.source.c_str(), kind_name(goal.kind),
                goal.unit.c_str(), estimator ? ", evaluated by " : "",
                estimator ? estimator->info().name.c_str() : "");
    std::printf("\n  %-24s %8s %14s   %s\n", "region", "sensors", "area", "mean target (r g b)");
    double total_area = 0;
    for (size_t r = 0; r < goal.regions.size(); ++r) {
        const GoalRegion& region = goal.regions[r];
        double area = 0;
        for (uint32_t t : region.select.select(scene, "region '" + region.name + "'"))
            area += scene.triangle_area(t);
        total_area += area;
        size_t count = 0;
        double sum[3] = {0, 0, 0};
        for (const Sensor& s : sensors) {
            if (s.region != r) continue;
            ++count;
            for (int c = 0; c < 3; ++c) sum[c] += s.target[c];
        }
        const double n = count ? double(count) : 1.0;
        std::printf("  %-24s %8zu %14.4g   %.4g %.4g %.4g\n", region.name.c_str(), count, area,
                    sum[0] / n, sum[1] / n, sum[2] / n);
    }
    std::printf("  %-24s %8zu %14.4g   (area in scene units squared)\n", "total", sensors.size(), total_area);
    std::printf("sampled in %.3f s\n", seconds);

    if (!out_path.empty()) {
        // write_sensors_ply has no protected-inputs list, so inputs are guarded here.
        check_output_path(out_path, run_inputs({scene_args.path, goal_args.path}, &scene, registry.get()));
        std::vector<Rgb> values;
        values.reserve(sensors.size());
        for (const Sensor& s : sensors) values.push_back(s.target);
        write_sensors_ply(out_path, sensors, values);
        std::printf("wrote %s (%zu points, colour = target / max target)\n", out_path.c_str(), sensors.size());
    }
    return 0;
}

ILP_CLI_COMMAND("sensors", "sample the goal's measurement points; optionally write them as PLY",
                run_sensors);

}  // namespace ilp::cli
