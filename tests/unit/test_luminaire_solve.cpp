// The luminaire solver on a closed box room (no occluders inside, so an in-process analytic
// estimator is exact: E = Phi * I(gamma, C) * cos(theta) / d^2 with the luminaire's tabulated
// intensity per unit flux): ground truth made of two kinds of downlight-mounted fixtures must
// come back with its exact count, types and fluxes; rated bounds, flux_min and max_count hold.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"
#include "ilp/solver.hpp"
#include "unit/profiled_box_room.hpp"

using namespace ilp;
using ilp_test::BoxRoomProfiledEstimator;
using ilp_test::cosine_power_luminaire;
using ilp_test::kLumPi;
using ilp_test::lum_box_room;

namespace {

struct LumProblem {
    Scene scene = lum_box_room();
    Goal goal;
    SensorSet sensors;
    BoxRoomProfiledEstimator est;
};

// Floor and wall sensors with targets from known luminaires (aimed down from the ceiling).
void make_truth(LumProblem& p, const std::vector<GroundTruthLight>& truth, int sensors) {
    p.goal = Goal::parse(R"({"type": "ground_truth", "unit": "lx", "sensors": )" + std::to_string(sensors) +
                         R"(, "lights": [{"position": [1, 1, 1], "flux": 1}],
                             "regions": [{"name": "floor", "material": "floor", "facing": "up"},
                                         {"name": "walls", "material": "wall", "facing": "horizontal"}]})");
    p.goal.luminaires = {cosine_power_luminaire("downlight", 1, 1200, 11),
                         cosine_power_luminaire("spot", 12, 800, 8)};
    p.goal.lights = truth;
    p.sensors = sample_sensors(p.scene, p.goal);
    const Vec3 up = p.scene.up();
    apply_ground_truth(p.goal, p.est, p.sensors, &up);
}

GroundTruthLight lum_light(Vec3 position, float flux, int type) {
    GroundTruthLight l(position, Rgb(flux));
    l.luminaire = type;
    return l;
}

}  // namespace

TEST_CASE("luminaire solver: ground truth of two fixture types on the ceiling is recovered exactly") {
    const float y = 2.5f - 0.02f;  // the mount offset below the ceiling
    const std::vector<GroundTruthLight> truth = {lum_light({1.3f, y, 1.1f}, 900, 0), lum_light({4.6f, y, 1.2f}, 1100, 0),
                                                 lum_light({2.9f, y, 2.9f}, 700, 0), lum_light({4.8f, y, 3.1f}, 500, 1)};
    LumProblem p;
    make_truth(p, truth, 600);
    CandidateOptions co;
    co.target_count = 3000;
    SolveOptions o;
    const auto t0 = std::chrono::steady_clock::now();
    const LightDesign d = solve_luminaires(p.scene, p.sensors, p.goal.luminaires, co, ColumnSource(p.est, p.sensors), o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("found " << d.lights.size() << " lights, error " << d.error << " %, " << d.candidate_count
                     << " candidates, " << seconds << " s");
    REQUIRE(d.lights.size() == truth.size());
    double worst_flux = 0, worst_distance = 0;
    for (const GroundTruthLight& g : truth) {
        const Light* best = nullptr;
        for (const Light& l : d.lights)
            if (!best || length(l.position - g.position) < length(best->position - g.position)) best = &l;
        REQUIRE(best != nullptr);
        CHECK(best->luminaire == p.goal.luminaires[size_t(g.luminaire)].name);
        worst_distance = std::max(worst_distance, double(length(best->position - g.position)));
        worst_flux = std::max(worst_flux, std::fabs(double(best->flux.g) - g.flux.g) / g.flux.g);
        CHECK(best->aim.y == doctest::Approx(-1.0));
    }
    MESSAGE("worst position error " << worst_distance << " m, worst flux error " << 100 * worst_flux << " %");
    CHECK(d.error < 0.1);
    CHECK(worst_flux < 1e-3);
    CHECK(worst_distance < 0.01);
    // The result re-evaluated through the estimator (profiles and aims) gives the same error.
    CHECK(design_error(p.sensors, d.lights, p.goal.luminaires, ColumnSource(p.est, p.sensors)) == doctest::Approx(d.error).epsilon(0.02));
    // Schedule and watts: per type, and the installed total is their sum.
    REQUIRE(d.schedule.size() == 2);
    CHECK(d.schedule[0].count == 3);
    CHECK(d.schedule[1].count == 1);
    CHECK(d.installed_watts == doctest::Approx(d.schedule[0].watts + d.schedule[1].watts));
    CHECK(d.schedule[0].watts == doctest::Approx(11.0 * (900 + 1100 + 700) / 1200).epsilon(1e-3));
    CHECK(d.schedule[1].watts == doctest::Approx(8.0 * 500 / 800).epsilon(1e-3));
}

TEST_CASE("luminaire solver: fluxes stay within the rating, max_count and flux_min hold") {
    const float y = 2.5f - 0.02f;
    // Two bright downlights (1100 lm each) where only one type of at most 1000 lm may be used:
    // the design needs more lights, each within its rating.
    LumProblem p;
    make_truth(p, {lum_light({1.5f, y, 2.0f}, 1100, 0), lum_light({4.5f, y, 2.0f}, 1100, 0)}, 400);
    std::vector<Luminaire> rated = {cosine_power_luminaire("downlight", 1, 1000, 10)};
    CandidateOptions co;
    co.target_count = 2000;
    SolveOptions o;
    LightDesign d = solve_luminaires(p.scene, p.sensors, rated, co, ColumnSource(p.est, p.sensors), o);
    MESSAGE("rated at 1000 lm: " << d.lights.size() << " lights, error " << d.error << " %");
    CHECK(d.lights.size() >= 3);
    for (const Light& l : d.lights) {
        CHECK(l.flux.g <= 1000.0f * (1 + 1e-6f));
        CHECK(l.dimming <= 1.0);
        CHECK(l.watts == doctest::Approx(10.0 * l.dimming));
    }
    // max_count 2 of that type: never more than two, each still within its rating.
    rated[0].max_count = 2;
    d = solve_luminaires(p.scene, p.sensors, rated, co, ColumnSource(p.est, p.sensors), o);
    MESSAGE("max_count 2: " << d.lights.size() << " lights, error " << d.error << " %");
    CHECK(d.lights.size() <= 2);
    for (const Light& l : d.lights) CHECK(l.flux.g <= 1000.0f * (1 + 1e-6f));
    // flux_min: every light is off or at least flux_min.
    rated[0].max_count = 0;
    rated[0].flux_min = 600;
    d = solve_luminaires(p.scene, p.sensors, rated, co, ColumnSource(p.est, p.sensors), o);
    MESSAGE("flux_min 600: " << d.lights.size() << " lights, error " << d.error << " %");
    for (const Light& l : d.lights) {
        CHECK(l.flux.g >= 600.0f * (1 - 1e-6f));
        CHECK(l.flux.g <= 1000.0f * (1 + 1e-6f));
    }
}

namespace {

// Degrees between a light's aim and down (-y in the box room).
double tilt_from_down(Vec3 aim) {
    return std::acos(std::clamp(double(-aim.y) / double(length(aim)), -1.0, 1.0)) * 180.0 / kLumPi;
}

Luminaire free_spot(double max_tilt) {
    Luminaire l = cosine_power_luminaire("spot", 12, 800, 8);
    l.aim = AimRule::Free;
    l.max_tilt_deg = max_tilt;
    return l;
}

Vec3 tilted(double tilt_deg, double azimuth_deg) {
    const double t = tilt_deg * kLumPi / 180, a = azimuth_deg * kLumPi / 180;
    return normalize(Vec3{float(std::sin(t) * std::cos(a)), float(-std::cos(t)), float(std::sin(t) * std::sin(a))});
}

}  // namespace

TEST_CASE("luminaire solver: tilted spots of a ground truth come back with their aims (aim free)") {
    const float y = 2.5f - 0.02f;
    std::vector<GroundTruthLight> truth = {lum_light({1.4f, y, 1.2f}, 700, 0), lum_light({4.3f, y, 1.5f}, 600, 0),
                                           lum_light({3.0f, y, 3.0f}, 750, 0)};
    truth[0].aim = tilted(25, 200);
    truth[1].aim = tilted(32, -30);
    truth[2].aim = tilted(12, 100);
    LumProblem p;
    p.goal = Goal::parse(R"({"type": "ground_truth", "unit": "lx", "sensors": 400,
                             "lights": [{"position": [1, 1, 1], "flux": 1}],
                             "regions": [{"name": "floor", "material": "floor", "facing": "up"},
                                         {"name": "walls", "material": "wall", "facing": "horizontal"}]})");
    p.goal.luminaires = {free_spot(40)};
    p.goal.lights = truth;
    p.sensors = sample_sensors(p.scene, p.goal);
    const Vec3 up = p.scene.up();
    apply_ground_truth(p.goal, p.est, p.sensors, &up);
    CandidateOptions co;
    co.target_count = 1000;
    const auto t0 = std::chrono::steady_clock::now();
    const LightDesign d = solve_luminaires(p.scene, p.sensors, p.goal.luminaires, co, ColumnSource(p.est, p.sensors), SolveOptions{});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("free spots: " << d.lights.size() << " lights, error " << d.error << " %, " << seconds << " s");
    REQUIRE(d.lights.size() == truth.size());
    double worst_flux = 0, worst_aim = 0, worst_distance = 0;
    for (const GroundTruthLight& g : truth) {
        const Light* best = nullptr;
        for (const Light& l : d.lights)
            if (!best || length(l.position - g.position) < length(best->position - g.position)) best = &l;
        REQUIRE(best != nullptr);
        CHECK(best->luminaire == "spot");
        worst_flux = std::max(worst_flux, std::fabs(double(best->flux.g) - g.flux.g) / g.flux.g);
        const double cosine = std::clamp(double(dot(best->aim, *g.aim)), -1.0, 1.0);
        worst_aim = std::max(worst_aim, std::acos(cosine) * 180 / kLumPi);
        worst_distance = std::max(worst_distance, double(length(best->position - g.position)));
    }
    MESSAGE("worst flux error " << 100 * worst_flux << " %, worst aim error " << worst_aim << " deg, worst position error "
                                << worst_distance << " m");
    CHECK(worst_flux < 1e-3);
    CHECK(worst_aim < 0.5);
    CHECK(worst_distance < 0.01);
    CHECK(d.error < 0.1);
    for (const Light& l : d.lights) {
        CHECK(length(l.aim) == doctest::Approx(1.0).epsilon(1e-5));
        CHECK(tilt_from_down(l.aim) <= 40.0 + 1e-3);
    }
    // The design re-evaluated through the estimator with its aims gives its error.
    CHECK(design_error(p.sensors, d.lights, p.goal.luminaires, ColumnSource(p.est, p.sensors)) == doctest::Approx(d.error).epsilon(0.02));
}

TEST_CASE("luminaire solver: a free spot lights a wall better than one aimed down, within max_tilt") {
    LumProblem p;
    p.goal = Goal::parse(R"({"unit": "lx", "sensors": 200,
                             "regions": [{"name": "wall", "material": "wall", "facing": [-1, 0, 0],
                                          "box": {"min": [5.9, -1, -1], "max": [6.1, 3, 5]}, "target": 150}]})");
    p.sensors = sample_sensors(p.scene, p.goal);
    CandidateOptions co;
    co.target_count = 500;
    SolveOptions o;
    Luminaire down = free_spot(30);
    down.aim = AimRule::Down;
    const LightDesign d_down = solve_luminaires(p.scene, p.sensors, {down}, co, ColumnSource(p.est, p.sensors), o);
    const LightDesign d_free = solve_luminaires(p.scene, p.sensors, {free_spot(30)}, co, ColumnSource(p.est, p.sensors), o);
    MESSAGE("wall at x = 6: aimed down " << d_down.lights.size() << " lights, error " << d_down.error << " %; free (30 deg) "
                                         << d_free.lights.size() << " lights, error " << d_free.error << " %");
    CHECK(d_free.error < 0.8 * d_down.error);
    double most = 0;
    for (const Light& l : d_down.lights) CHECK(l.aim.y == -1.0f);
    for (const Light& l : d_free.lights) {
        most = std::max(most, tilt_from_down(l.aim));
        CHECK(tilt_from_down(l.aim) <= 30.0 + 1e-3);
        CHECK(length(l.aim) == doctest::Approx(1.0).epsilon(1e-5));
        CHECK(l.flux.g <= 800.0f * (1 + 1e-6f));
    }
    MESSAGE("most tilt " << most << " deg");
    CHECK(most > 5.0);  // the free spots do turn towards the wall
    // max_count still holds for a free type.
    Luminaire two = free_spot(30);
    two.max_count = 2;
    const LightDesign d_two = solve_luminaires(p.scene, p.sensors, {two}, co, ColumnSource(p.est, p.sensors), o);
    MESSAGE("max_count 2: " << d_two.lights.size() << " lights, error " << d_two.error << " %");
    CHECK(d_two.lights.size() <= 2);
    for (const Light& l : d_two.lights) CHECK(tilt_from_down(l.aim) <= 30.0 + 1e-3);
}

TEST_CASE("luminaire solver: one fixture type runs the coverage pipeline and recovers its ground truth") {
    const float y = 2.5f - 0.02f;
    const std::vector<GroundTruthLight> truth = {lum_light({1.2f, y, 1.3f}, 1000, 0), lum_light({3.1f, y, 2.6f}, 800, 0),
                                                 lum_light({4.9f, y, 1.1f}, 1150, 0)};
    LumProblem p;
    make_truth(p, truth, 400);
    const std::vector<Luminaire> one = {p.goal.luminaires[0]};
    CandidateOptions co;
    co.target_count = 2000;
    const LightDesign d = solve_luminaires(p.scene, p.sensors, one, co, ColumnSource(p.est, p.sensors), SolveOptions{});
    MESSAGE("one type: " << d.lights.size() << " lights, error " << d.error << " %");
    REQUIRE(d.lights.size() == truth.size());
    for (const GroundTruthLight& g : truth) {
        const Light* best = nullptr;
        for (const Light& l : d.lights)
            if (!best || length(l.position - g.position) < length(best->position - g.position)) best = &l;
        CHECK(std::fabs(double(best->flux.g) - g.flux.g) / g.flux.g < 1e-3);
        CHECK(best->luminaire == "downlight");
    }
    CHECK(d.error < 0.1);
}

namespace {

double closest_pair(const std::vector<Light>& lights) {
    double d = std::numeric_limits<double>::infinity();
    for (size_t a = 0; a < lights.size(); ++a)
        for (size_t b = a + 1; b < lights.size(); ++b) d = std::min(d, double(length(lights[a].position - lights[b].position)));
    return d;
}

}  // namespace

TEST_CASE("luminaire solver: no two lights of a design closer than the minimum spacing") {
    const float y = 2.5f - 0.02f;
    // Two spots of 1100 lm where one type of at most 1000 lm may be used: the unconstrained
    // optimum puts two fixtures at each true place (a few cm apart at most); the design must
    // keep them kMinLuminaireSpacing apart.
    LumProblem p;
    make_truth(p, {lum_light({1.5f, y, 2.0f}, 1100, 1), lum_light({4.5f, y, 2.0f}, 1100, 1)}, 400);
    std::vector<Luminaire> rated = {cosine_power_luminaire("spot", 12, 1000, 10)};
    CandidateOptions co;
    co.target_count = 2000;
    const LightDesign d = solve_luminaires(p.scene, p.sensors, rated, co, ColumnSource(p.est, p.sensors), SolveOptions{});
    MESSAGE("spots rated 1000 lm for 1100 lm each: " << d.lights.size() << " lights, error " << d.error
                                                      << " %, closest pair " << closest_pair(d.lights) << " m");
    CHECK(d.lights.size() >= 4);
    CHECK(closest_pair(d.lights) >= double(kMinLuminaireSpacing) * (1 - 1e-4));
    for (const Light& l : d.lights) CHECK(l.flux.g <= 1000.0f * (1 + 1e-6f));
}

TEST_CASE("luminaire solver: the library fills W/m^2 over the goal's area") {
    const Scene scene = lum_box_room();
    const Goal floor = Goal::parse(R"({"unit": "lx", "regions": [{"material": "floor", "facing": "up", "target": 100}]})");
    CHECK(goal_area(scene, floor) == doctest::Approx(24.0));  // the 6 x 4 m floor
    LightDesign d;
    d.installed_watts = 48;
    CHECK(fill_watts_per_m2(d, scene, floor) == doctest::Approx(2.0));
    CHECK(d.watts_per_m2 == doctest::Approx(2.0));
    // Floor and walls, the floor selected twice: each triangle counts once (24 + 2 * 2.5 * (6 + 4)).
    const Goal both = Goal::parse(R"({"unit": "lx", "regions": [{"material": "floor", "target": 100},
                                     {"material": ["floor", "wall"], "target": 50}]})");
    CHECK(fill_watts_per_m2(d, scene, both) == doctest::Approx(48.0 / 74.0));
}

TEST_CASE("luminaire solver: exact_lights holds when spacing out removes a light") {
    const float y = 2.5f - 0.02f;
    // As in the spacing case: 1100 lm asked where a fixture gives 1000 lm, so the unconstrained
    // optimum puts two fixtures at each true place, closer than the spacing allows: with
    // exact_lights the design has exactly that many lights, spaced out (a light removed for
    // spacing is grown back elsewhere).
    LumProblem p;
    make_truth(p, {lum_light({1.5f, y, 2.0f}, 1100, 1), lum_light({4.5f, y, 2.0f}, 1100, 1)}, 300);
    std::vector<Luminaire> rated = {cosine_power_luminaire("spot", 12, 1000, 10)};
    CandidateOptions co;
    co.target_count = 1000;
    for (size_t n : {3u, 4u}) {
        SolveOptions o;
        o.exact_lights = n;
        const LightDesign d = solve_luminaires(p.scene, p.sensors, rated, co, ColumnSource(p.est, p.sensors), o);
        MESSAGE("exact_lights " << n << ": " << d.lights.size() << " lights, error " << d.error << " %, closest pair "
                                << closest_pair(d.lights) << " m");
        CHECK(d.lights.size() == n);
        CHECK(closest_pair(d.lights) >= double(kMinLuminaireSpacing) * (1 - 1e-4));
        for (const Light& l : d.lights) CHECK(l.flux.g <= 1000.0f * (1 + 1e-6f));
    }
}
