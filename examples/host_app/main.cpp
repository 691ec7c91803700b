// A minimal host of libilp, written against the public API only (ilp/ilp.hpp): scene + goal
// -> sensors -> candidate lights -> contributions through the `direct` estimator plugin, found
// by name -> ilp::solve -> the lights, printed.
//
//   host_app SCENE GOAL [SENSORS] [CANDIDATES] [ESTIMATOR]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <ilp/ilp.hpp>

int main(int argc, char** argv) {
    if (argc < 3 || argc > 6) {
        std::fprintf(stderr, "usage: %s SCENE GOAL [SENSORS] [CANDIDATES] [ESTIMATOR]\n", argv[0]);
        return 2;
    }
    try {
        const ilp::Scene scene = ilp::Scene::load(argv[1]);
        ilp::Goal goal = ilp::Goal::load(argv[2]);
        if (argc > 3) goal.sensor_count = std::atoi(argv[3]);

        // Plugins are found in ILP_PLUGIN_PATH and in the folder installed beside libilp.
        ilp::PluginRegistry registry;
        const std::string name = argc > 5 ? argv[5] : "direct";
        std::unique_ptr<ilp::RadianceEstimator> estimator = registry.create(name);
        estimator->set_scene(scene);

        ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
        if (goal.kind == ilp::GoalKind::GroundTruth) ilp::apply_ground_truth(goal, *estimator, sensors);

        ilp::CandidateOptions candidate_options;
        if (argc > 4) candidate_options.target_count = std::strtoul(argv[4], nullptr, 10);
        const ilp::CandidateSet candidates = ilp::CandidateSet::build(scene, sensors, candidate_options);

        // The estimator as the solver sees it: the columns of any light position at these sensors.
        const ilp::ColumnSource columns(*estimator, sensors);
        const ilp::ContributionMatrix contributions = ilp::compute_contributions(columns, candidates);
        const ilp::LightDesign design = ilp::solve(sensors, candidates, contributions, columns);

        std::printf("%s: %zu triangles; %zu sensors, %zu candidates, estimator %s %s\n",
                    scene.source().c_str(), scene.triangle_count(), sensors.size(),
                    candidates.size(), estimator->info().name.c_str(),
                    estimator->info().version.c_str());
        // The solver works in whatever unit the goal is in; the goal names it.
        const std::string flux_unit = ilp::flux_unit_for(goal.unit);
        std::printf("%zu lights, relative error %.2f %% (goal in %s, flux in %s)\n",
                    design.lights.size(), design.error, goal.unit.c_str(), flux_unit.c_str());
        for (size_t i = 0; i < design.lights.size(); ++i) {
            const ilp::Light& l = design.lights[i];
            std::printf("  light %2zu  at (%7.3f, %7.3f, %7.3f)  flux (%.1f, %.1f, %.1f) %s\n", i,
                        l.position.x, l.position.y, l.position.z, l.flux.r, l.flux.g, l.flux.b,
                        flux_unit.c_str());
        }
        return 0;
    } catch (const ilp::Error& e) {
        std::fprintf(stderr, "host_app: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "host_app: internal error: %s\n", e.what());
        return 3;
    }
}
