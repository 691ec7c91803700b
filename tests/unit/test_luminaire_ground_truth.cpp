// The paper's correctness experiment with luminaires: targets made in the demo apartment by
// known fixtures (the demo's downlight.ies and spot30.ldt) aimed down from the ceilings, through
// the direct estimator (shadow rays weighted by the profiles); the solver must give back the
// exact count, the type of each light and its flux, at an error below 0.1 %.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <string>

#include "ilp/candidates.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"

using namespace ilp;

namespace {

bool have_apartment_and_photometry() {
    const std::string src = ILP_SOURCE_DIR;
    return std::ifstream(src + "/demo/apartment.obj").good() && std::ifstream(src + "/demo/downlight.ies").good() &&
           std::ifstream(src + "/demo/spot30.ldt").good();
}

// Known luminaires 2 cm below the 2.6 m ceilings (the mount offset), in five of the rooms.
std::string apartment_luminaire_goal() {
    const std::string demo = std::string(ILP_SOURCE_DIR) + "/demo/";
    return R"({"type": "ground_truth", "unit": "lx", "sensors": 500, "seed": 1,
      "luminaires": [
        {"name": "downlight", "photometry": ")" + demo + R"(downlight.ies", "watts": 11,
         "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}},
        {"name": "spot", "photometry": ")" + demo + R"(spot30.ldt", "watts": 8,
         "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}}],
      "lights": [
        {"position": [1.63, 2.58, 1.21], "flux": 1000, "luminaire": "downlight"},
        {"position": [5.52, 2.58, 1.33], "flux": 900, "luminaire": "downlight"},
        {"position": [8.74, 2.58, 1.18], "flux": 1150, "luminaire": "downlight"},
        {"position": [10.37, 2.58, 3.04], "flux": 700, "luminaire": "spot"},
        {"position": [2.41, 2.58, 7.17], "flux": 1050, "luminaire": "downlight"},
        {"position": [6.47, 2.58, 7.26], "flux": 600, "luminaire": "spot"},
        {"position": [10.18, 2.58, 7.09], "flux": 800, "luminaire": "downlight"}],
      "regions": [{"name": "floors", "material": "floor", "facing": "up"},
                  {"name": "walls", "material": "wall", "facing": "horizontal"}]})";
}

}  // namespace

TEST_CASE("luminaire solver: apartment ground truth of downlights and spots comes back exactly") {
    if (!have_apartment_and_photometry()) {
        MESSAGE("demo apartment or photometry absent: skipped");
        return;
    }
    const Scene scene = Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    const Goal goal = Goal::parse(apartment_luminaire_goal(), "apartment-luminaires");
    PluginRegistry registry({ILP_PLUGIN_DIR}, false, false);
    auto est = registry.create("direct");
    est->set_scene(scene);
    SensorSet sensors = sample_sensors(scene, goal);
    const Vec3 up = scene.up();
    apply_ground_truth(goal, *est, sensors, &up);
    CandidateOptions co;
    co.target_count = 4000;
    const auto t0 = std::chrono::steady_clock::now();
    const LightDesign d = solve_luminaires(scene, sensors, goal.luminaires, co, ColumnSource(*est, sensors), SolveOptions{});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("found " << d.lights.size() << " lights, error " << d.error << " %, " << d.candidate_count
                     << " candidates, " << seconds << " s");
    REQUIRE(d.lights.size() == goal.lights.size());
    double worst_flux = 0, worst_distance = 0;
    bool types_match = true;
    for (const GroundTruthLight& g : goal.lights) {
        const Light* best = nullptr;
        for (const Light& l : d.lights)
            if (!best || length(l.position - g.position) < length(best->position - g.position)) best = &l;
        types_match = types_match && best->luminaire == goal.luminaires[size_t(g.luminaire)].name;
        worst_distance = std::max(worst_distance, double(length(best->position - g.position)));
        worst_flux = std::max(worst_flux, std::fabs(double(best->flux.g) - g.flux.g) / g.flux.g);
    }
    MESSAGE("worst position error " << worst_distance << " m, worst flux error " << 100 * worst_flux << " %");
    CHECK(types_match);
    CHECK(d.error < 0.1);
    CHECK(worst_flux < 1e-3);
    CHECK(design_error(sensors, d.lights, goal.luminaires, ColumnSource(*est, sensors)) == doctest::Approx(d.error).epsilon(0.05));
}
