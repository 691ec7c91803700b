// The paper's correctness test (§4): targets made by known lights in the demo apartment through
// the direct estimator; the solver must find about as many lights, and after refinement an
// error of at most 1 % (paper: 0.9 % with 10 lights). Several light sets, not one lucky case.
// 300 sensors and an 8,000-cell grid (6,600 candidates) rather than the paper's 500 and ~15,000:
// recovery is exact there too (10 of 10 lights, 0.002 %), at a third of the cost; the paper's
// scale is bench_truth's (bench/RESULTS.md).
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"

using namespace ilp;

namespace {

struct Outcome {
    LightDesign design;
    double recheck = 0;
    double max_distance = 0;   // from each true light to the nearest found light
};

Outcome recover(const std::vector<size_t>& subset, int sensor_count, size_t cells) {
    const std::string src = ILP_SOURCE_DIR;
    Scene scene = Scene::load(src + "/demo/apartment.obj");
    Goal goal = Goal::load(src + "/demo/apartment-ground-truth.json");
    if (!subset.empty()) {
        std::vector<GroundTruthLight> chosen;
        for (size_t k : subset) chosen.push_back(goal.lights.at(k));
        goal.lights = chosen;
    }
    goal.sensor_count = sensor_count;
    PluginRegistry registry({ILP_PLUGIN_DIR}, false, false);
    auto est = registry.create("direct");
    est->set_scene(scene);
    SensorSet sensors = sample_sensors(scene, goal);
    apply_ground_truth(goal, *est, sensors);
    CandidateOptions co;
    co.target_count = cells;
    CandidateSet cand = CandidateSet::build(scene, sensors, co);
    ContributionMatrix m = compute_contributions(*est, cand, sensors);
    SolveOptions o;
    Outcome out;
    out.design = solve(sensors, cand, m, ColumnSource(*est, sensors), o);
    out.recheck = design_error(sensors, out.design.lights, ColumnSource(*est, sensors));
    for (const auto& g : goal.lights) {
        double best = 1e30;
        for (const auto& l : out.design.lights) best = std::min(best, double(length(l.position - g.position)));
        out.max_distance = std::max(out.max_distance, best);
    }
    MESSAGE(goal.lights.size() << " true lights: found " << out.design.lights.size() << ", error "
                               << out.design.error << " % (cut " << out.design.error_before_refine
                               << " %), farthest true light " << out.max_distance << " m from a found one, "
                               << out.design.candidate_count << " candidates, "
                               << out.design.timings.back().seconds << " s");
    return out;
}

bool have_demo() {
    return std::ifstream(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj").good();
}

}  // namespace

TEST_CASE("solver: ground truth, apartment with its 10 lights is recovered below 1 %") {
    if (!have_demo()) {
        MESSAGE("demo/apartment.obj absent: skipped");
        return;
    }
    Outcome r = recover({}, 300, 8000);
    CHECK(r.design.lights.size() >= 9);
    CHECK(r.design.lights.size() <= 11);
    CHECK(r.design.error <= 1.0);
    CHECK(r.recheck == doctest::Approx(r.design.error).epsilon(0.01));
    CHECK(r.max_distance < 0.25);
}

TEST_CASE("solver: ground truth, other light sets in the apartment (6 and 8 lights)") {
    if (!have_demo()) {
        MESSAGE("demo/apartment.obj absent: skipped");
        return;
    }
    for (const auto& subset : {std::vector<size_t>{0, 2, 3, 5, 7, 9}, std::vector<size_t>{0, 1, 2, 4, 5, 6, 8, 9}}) {
        Outcome r = recover(subset, 300, 8000);
        CHECK(r.design.lights.size() + 1 >= subset.size());
        CHECK(r.design.lights.size() <= subset.size() + 1);
        CHECK(r.design.error <= 1.0);
        CHECK(r.max_distance < 0.25);
    }
}
