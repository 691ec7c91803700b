// Every light of every method's design is admissible on the shared real interiors (free
// placement, the bench's uniform briefs), checked against the library's admissible() and
// independently (brute-force distance to every triangle, distance to every sensor). The scenes
// live in ../shared/scenes beside the repository; a missing folder is reported, not hidden.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/reachability.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "unit/test_distance.hpp"

using ilp::Vec3;


TEST_CASE("shared scenes: every light of every method is admissible") {
    namespace fs = std::filesystem;
    const std::string root = ILP_SHARED_SCENES;
    if (!fs::is_directory(root)) {
        MESSAGE("SKIPPED: " << root << " is absent (the shared real scenes live beside the repository)");
        return;
    }
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    size_t scenes = 0;
    for (const char* name : {"cornell-box", "veach-ajar", "sponza-dabrovic", "sibenik", "breakfast-room"}) {
        const fs::path dir = fs::path(root) / name;
        fs::path obj;
        if (fs::is_directory(dir))
            for (const auto& e : fs::directory_iterator(dir))
                if (e.path().extension() == ".obj") obj = e.path();
        if (obj.empty()) {
            MESSAGE("SKIPPED: " << dir.string() << " has no scene");
            continue;
        }
        ++scenes;
        CAPTURE(name);
        const ilp::Scene s = ilp::Scene::load(obj.string());
        ilp::Goal goal = ilp::Goal::load(std::string(ILP_SOURCE_DIR) + "/bench/goals/" + name + "-uniform.json");
        goal.sensor_count = 100;
        auto est = reg.create("direct");
        est->set_scene(s);
        ilp::CandidateOptions co = ilp::apply_placement({}, goal.placement);
        co.target_count = 1000;  // admissibility does not depend on the grid's size
        const ilp::ReachableSensors r = ilp::sample_reachable_sensors(s, goal, co);
        co.space = r.space;
        const ilp::CandidateSet c = ilp::CandidateSet::build(s, r.sensors, co);
        const ilp::ContributionMatrix m = ilp::compute_contributions(*est, c, r.sensors);
        for (const char* method : {"coverage", "greedy", "nnls-threshold", "hld"}) {
            CAPTURE(method);
            ilp::SolveOptions so;
            so.method = method;
            so.annealing_iterations = 50;
            so.refine_sweeps = 1;
            const ilp::LightDesign d = ilp::solve(r.sensors, c, m, ilp::ColumnSource(*est, r.sensors), so);
            REQUIRE(!d.lights.empty());
            CHECK(d.bound_error >= 0);
            for (const ilp::Light& l : d.lights) {
                const Vec3 p = l.position;
                CHECK(c.admissible(p));
                const float nearest = ilp_test::scene_distance(s, p);
                CHECK(nearest >= co.min_distance_geometry * 0.999f);
                float goal_d = std::numeric_limits<float>::infinity();
                for (const ilp::Sensor& x : r.sensors) goal_d = std::fmin(goal_d, length(x.position - p));
                CHECK(goal_d >= co.min_distance_goal * 0.999f);
                CHECK(std::isfinite(l.flux.r));
                CHECK(std::isfinite(l.flux.g));
                CHECK(std::isfinite(l.flux.b));
            }
        }
    }
    MESSAGE(scenes << " shared scenes checked");
}
