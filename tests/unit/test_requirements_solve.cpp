// Requirements goals solved: the flux LP against hand-checked optima, the search on a closed
// box room (an in-process analytic estimator is exact there: E = Phi I(gamma) cos(theta) / d^2),
// infeasible briefs named, compliance at independent sensors, and the lumen-method baseline.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/report.hpp"
#include "ilp/requirements.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"
#include "requirements/flux_lp.hpp"
#include "unit/profiled_box_room.hpp"
#include "unit/test_strings.hpp"

using namespace ilp;
using ilp::requirements::FluxProblem;
using ilp::requirements::RegionLimits;

namespace {

constexpr double kReqPi = 3.14159265358979323846;

// The box room, its exact estimator and a Lambertian downlight (cos^1) on the ceiling, shared
// with the luminaire solver's tests.
using ReqRoomEstimator = ilp_test::BoxRoomProfiledEstimator;
inline Scene req_room() { return ilp_test::lum_box_room(); }
Luminaire req_downlight(double flux_max, double watts) {
    return ilp_test::cosine_power_luminaire("downlight", 1.0, flux_max, watts);
}

Goal req_goal(const std::string& regions, int sensors, uint64_t seed = 1) {
    Goal g = Goal::parse(R"({"type": "requirements", "sensors": )" + std::to_string(sensors) + R"(, "seed": )" +
                         std::to_string(seed) + R"(, "regions": )" + regions + "}");
    g.luminaires = {req_downlight(1000, 10)};
    return g;
}

// The check set of a round: another seed and 4x the sensors.
SensorSet req_check_sensors(const Scene& scene, Goal goal, size_t round = 0) {
    goal.seed += 1000 + round;
    goal.sensor_count *= 4;
    for (GoalRegion& r : goal.regions)
        if (r.sensors > 0) r.sensors *= 4;
    return sample_sensors(scene, goal);
}


// The box room's 300 lx floor brief (150 sensors, U0 `u0`), its sensors, the 600-candidate
// placement, the exact estimator and the check sampler: what the search tests below share.
struct FloorBrief {
    Scene scene = req_room();
    Goal goal;
    SensorSet sensors;
    CandidateOptions co;
    ReqRoomEstimator est;
    CheckSampler sampler;
    explicit FloorBrief(const std::string& u0 = "0.4")
        : goal(req_goal(R"([{"name": "floor", "material": "floor", "facing": "up", "maintained": 300, "uniformity": )" + u0 +
                            "}]",
                        150)),
          sensors(sample_sensors(scene, goal)),
          sampler([this](size_t round) { return req_check_sensors(scene, goal, round); }) {
        co.target_count = 600;
    }
    FloorBrief(const FloorBrief&) = delete;
    FloorBrief& operator=(const FloorBrief&) = delete;
};
struct FloorBriefU06 : FloorBrief {
    FloorBriefU06() : FloorBrief("0.6") {}
};

}  // namespace

TEST_CASE("requirements LP: one light over a plane needs exactly the flux that gives Em / MF") {
    // Isotropic light 2 m above five floor points: E_i = Phi h / (4 pi d_i^3).
    const double h = 2.0;
    const std::vector<double> xs = {0.0, 0.5, 1.0, 1.5, 2.0};
    std::vector<float> a;
    for (double x : xs) {
        const double d = std::sqrt(x * x + h * h);
        a.push_back(float(h / (4 * kReqPi * d * d * d)));
    }
    double mean = 0;
    for (float v : a) mean += v / double(a.size());
    const double em = 100, mf = 0.8;
    FluxProblem p;
    p.sensors = a.size();
    p.columns = {a.data()};
    p.cost = {1.0};
    p.lower = {0.0};
    p.upper = {std::numeric_limits<double>::infinity()};
    RegionLimits r;
    r.sensors = {0, 1, 2, 3, 4};
    r.mean_min = em / mf;
    p.regions = {r};
    const auto s = ilp::requirements::solve_flux_lp(p);
    REQUIRE(s.feasible);
    CHECK(s.flux[0] == doctest::Approx(em / mf / mean).epsilon(1e-6));
    CHECK(s.objective == doctest::Approx(em / mf / mean).epsilon(1e-6));
    // A rated flux below that is infeasible, and the best mean it reaches is its full output's.
    p.upper = {0.5 * em / mf / mean};
    CHECK(!ilp::requirements::solve_flux_lp(p).feasible);
    CHECK(ilp::requirements::max_region_mean(p, 0) == doctest::Approx(0.5 * em / mf).epsilon(1e-6));
}

TEST_CASE("requirements LP: the uniformity constraint binds where the cheap light alone is too uneven") {
    // Two sensors, two lights: E0 = x1 + 0.2 x2, E1 = 0.2 x1 + x2; light 2 costs 3x.
    const std::vector<float> c1 = {1.0f, 0.2f}, c2 = {0.2f, 1.0f};
    FluxProblem p;
    p.sensors = 2;
    p.columns = {c1.data(), c2.data()};
    p.cost = {1.0, 3.0};
    p.lower = {0.0, 0.0};
    p.upper = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    RegionLimits r;
    r.sensors = {0, 1};
    r.mean_min = 1.0;
    p.regions = {r};
    auto s = ilp::requirements::solve_flux_lp(p);
    REQUIRE(s.feasible);
    CHECK(s.flux[0] == doctest::Approx(1 / 0.6).epsilon(1e-6));  // mean 0.6 (x1 + x2) = 1, x2 = 0
    CHECK(s.flux[1] == doctest::Approx(0.0));
    // U0 >= 0.9: E1 = 0.9 mean binds, x2 = (0.34 / 0.46) x1, 0.6 (x1 + x2) = 1.
    p.regions[0].uniformity = 0.9;
    s = ilp::requirements::solve_flux_lp(p);
    REQUIRE(s.feasible);
    const double x1 = 1 / (0.6 * (1 + 0.34 / 0.46)), x2 = x1 * 0.34 / 0.46;
    CHECK(s.flux[0] == doctest::Approx(x1).epsilon(1e-6));
    CHECK(s.flux[1] == doctest::Approx(x2).epsilon(1e-6));
    CHECK(s.objective == doctest::Approx(x1 + 3 * x2).epsilon(1e-6));
    const double e0 = s.flux[0] + 0.2 * s.flux[1], e1 = 0.2 * s.flux[0] + s.flux[1];
    CHECK(e1 / (0.5 * (e0 + e1)) == doctest::Approx(0.9).epsilon(1e-6));
    // A max of 1.05 at every sensor with the mean at 1 and U0 0.9: E0 = 1.05 binds now.
    p.regions[0].max = 1.05;
    s = ilp::requirements::solve_flux_lp(p);
    REQUIRE(s.feasible);
    CHECK(s.flux[0] + 0.2 * s.flux[1] <= 1.05 + 1e-6);
    CHECK(s.flux[0] + 0.2 * s.flux[1] == doctest::Approx(1.05).epsilon(1e-6));
}

TEST_CASE("requirements: compliance of given illuminance, region by region") {
    Goal g = Goal::parse(R"({"type": "requirements", "regions": [
        {"name": "a", "maintained": 80, "uniformity": 0.5, "max": 200}, {"name": "b", "dark": true}]})");
    SensorSet s(5);
    for (size_t i = 0; i < 5; ++i) s[i].region = i < 3 ? 0 : 1;
    // a: 60, 100, 140 -> mean 100, maintained 80, U0 0.6; b: 1, 4 (dark level 5).
    std::vector<Rgb> e = {Rgb(60), Rgb(100), Rgb(140), Rgb(1), Rgb(4)};
    ComplianceReport c = check_compliance(g, s, e);
    CHECK(c.compliant);
    CHECK(c.regions[0].mean == doctest::Approx(100));
    CHECK(c.regions[0].maintained == doctest::Approx(80));
    CHECK(c.regions[0].uniformity == doctest::Approx(0.6));
    e[0] = Rgb(40);  // mean 93.3, maintained 74.7 < 80, U0 0.43 < 0.5
    e[4] = Rgb(6);
    c = check_compliance(g, s, e);
    CHECK(!c.compliant);
    CHECK(!c.regions[0].compliant);
    CHECK(ilp_test_strings::contains(c.regions[0].failure, "maintained"));
    CHECK(ilp_test_strings::contains(c.regions[0].failure, "U0"));
    CHECK(!c.regions[1].compliant);
    CHECK(ilp_test_strings::contains(c.regions[1].failure, "dark"));
}

TEST_CASE_FIXTURE(FloorBrief, "requirements: a box room designed, checked at independent sensors, against the lumen grid") {
    const SensorSet check = req_check_sensors(scene, goal);
    REQUIRE(check.size() == 4 * sensors.size());
    const RequirementDesign d = solve_requirements(scene, goal, sensors, sampler, co, est);
    std::string notes;
    for (const std::string& n : d.notes) notes += n + "\n";
    MESSAGE(d.design.lights.size() << " lights, " << d.power << " W (relaxation " << d.relaxation_power << " W), "
                                   << d.rounds << " round(s), check mean " << d.check.regions[0].maintained
                                   << " lx maintained, U0 " << d.check.regions[0].uniformity << "\n" << notes);
    CHECK(d.check.compliant);
    CHECK(d.search.compliant);
    CHECK(d.check.sensors == check.size());
    CHECK(d.check.regions[0].maintained >= 300 * (1 - 1e-6));
    CHECK(d.check.regions[0].uniformity >= 0.4 - 1e-6);
    // The power is the LP's and no less than the relaxation's lower bound (within the tolerance).
    CHECK(d.power >= d.relaxation_power * (1 - 1e-9));
    CHECK(d.power <= d.relaxation_power * 1.3);
    CHECK(d.design.installed_watts == doctest::Approx(d.power));
    // The room's floor is 24 m^2: 300 / 0.8 lx there is at least 9000 lm reaching it, 90 W at 100 lm/W.
    CHECK(d.power >= 90.0);
    // Every light sits on an admissible position of its mount, within its rating.
    CandidateOptions mounted = co;
    mounted.mounting = goal.luminaires[0].mount;
    mounted.mounting_offset = goal.luminaires[0].mount_offset;
    mounted.near_geometry = 0;
    const CandidateSet set = CandidateSet::build(scene, sensors, mounted);
    for (const Light& l : d.design.lights) {
        CHECK(set.admissible(l.position));
        CHECK(l.flux.g <= 1000 * (1 + 1e-9));
        CHECK(l.luminaire == "downlight");
    }
    // The lumen-method grid complies too, with more watts.
    RequirementOptions grid;
    grid.method = "lumen-grid";
    const RequirementDesign g = solve_requirements(scene, goal, sensors, sampler, co, est, grid);
    MESSAGE("lumen grid: " << g.design.lights.size() << " lights, " << g.power << " W, compliant " << g.check.compliant
                           << " " << g.check.regions[0].failure << ", " << g.rounds << " rounds");
    CHECK(g.check.compliant);
    CHECK(g.power >= d.power);
    for (const Light& l : g.design.lights) CHECK(l.dimming == doctest::Approx(1.0));
}

TEST_CASE("requirements: an infeasible brief names the region and the shortfall") {
    const Scene scene = req_room();
    // 1e6 lx from 1000 lm downlights on a 24 m^2 ceiling: out of reach.
    const Goal goal = req_goal(R"([{"name": "walls", "material": "wall", "facing": "horizontal", "maintained": 100},
                                  {"name": "floor", "material": "floor", "facing": "up", "maintained": 1000000}])", 80);
    const SensorSet sensors = sample_sensors(scene, goal);
    CandidateOptions co;
    co.target_count = 300;
    ReqRoomEstimator est;
    std::string message;
    try {
        solve_requirements(scene, goal, sensors, [&](size_t r) { return req_check_sensors(scene, goal, r); }, co, est);
    } catch (const Error& e) {
        message = e.what();
    }
    MESSAGE(message);
    CHECK(ilp_test_strings::contains(message, "region 'floor'"));
    CHECK(!ilp_test_strings::contains(message, "region 'walls'"));
    CHECK(ilp_test_strings::contains(message, "short"));
    // A dark floor beside a lit wall: each alone is possible, together not.
    const Goal conflict = req_goal(R"([{"name": "walls", "material": "wall", "facing": "horizontal", "maintained": 200},
                                      {"name": "floor", "material": "floor", "facing": "up", "dark": true}])", 80);
    message.clear();
    try {
        solve_requirements(scene, conflict, sample_sensors(scene, conflict),
                           [&](size_t r) { return req_check_sensors(scene, conflict, r); }, co, est);
    } catch (const Error& e) {
        message = e.what();
    }
    MESSAGE(message);
    CHECK(ilp_test_strings::contains(message, "region 'floor' cannot stay at or below"));
}

TEST_CASE("requirements: isotropic lights without luminaires, power is the total flux") {
    const Scene scene = req_room();
    Goal goal = Goal::parse(R"({"type": "requirements", "sensors": 120, "regions": [
        {"name": "floor", "material": "floor", "facing": "up", "maintained": 200, "uniformity": 0.5}]})");
    const SensorSet sensors = sample_sensors(scene, goal);
    CandidateOptions co;
    co.target_count = 400;
    ReqRoomEstimator est;
    const RequirementDesign d =
        solve_requirements(scene, goal, sensors, [&](size_t r) { return req_check_sensors(scene, goal, r); }, co, est);
    MESSAGE(d.design.lights.size() << " isotropic lights, " << d.power << " lm (relaxation " << d.relaxation_power << ")");
    CHECK(d.check.compliant);
    double flux = 0;
    for (const Light& l : d.design.lights) {
        CHECK(l.luminaire.empty());
        flux += l.flux.g;
    }
    CHECK(d.power == doctest::Approx(flux));
    CHECK(d.design.installed_watts == 0.0);
    // An isotropic light sends at most half its flux down: the floor's 24 m^2 at 250 lx need
    // more than 6,000 lm reaching it, so more than 12,000 lm in all.
    CHECK(flux > 2 * 24 * 200 / 0.8);
}

TEST_CASE("requirements: flux_min switches lights off or holds them, max_count is obeyed") {
    const Scene scene = req_room();
    Goal goal = req_goal(R"([{"name": "floor", "material": "floor", "facing": "up", "maintained": 200, "uniformity": 0.4}])", 120);
    goal.luminaires[0].flux_min = 300;  // dimmable to 30 %, not below: off, or 300 .. 1000 lm
    const SensorSet sensors = sample_sensors(scene, goal);
    auto sampler = [&](size_t r) { return req_check_sensors(scene, goal, r); };
    CandidateOptions co;
    co.target_count = 400;
    ReqRoomEstimator est;
    const RequirementDesign d = solve_requirements(scene, goal, sensors, sampler, co, est);
    MESSAGE(d.design.lights.size() << " lights at >= 300 lm, " << d.power << " W, " << d.rounds << " rounds, "
                                   << d.check.regions[0].failure);
    for (const std::string& n : d.notes) MESSAGE(n);
    CHECK(d.check.compliant);
    for (const Light& l : d.design.lights) {
        CHECK(l.flux.g >= 300 * (1 - 1e-6));
        CHECK(l.flux.g <= 1000 * (1 + 1e-6));
    }
    // At most 14 downlights (the relaxation lights 15 or more): fewer lights, each brighter; at most 2: the floor cannot be lit.
    goal.luminaires[0].flux_min = 0;
    goal.luminaires[0].max_count = 14;
    const RequirementDesign fourteen = solve_requirements(scene, goal, sensors, sampler, co, est);
    MESSAGE(fourteen.design.lights.size() << " lights with max_count 14, " << fourteen.power << " W");
    CHECK(fourteen.design.lights.size() <= 14);
    // It meets the requirements where it was solved; at the check sensors it may fall short (the
    // tightened re-solves need more than 14 lights), and then it says so.
    CHECK(fourteen.search.compliant);
    CHECK((fourteen.check.compliant || !fourteen.check.regions[0].failure.empty()));
    goal.luminaires[0].max_count = 2;
    std::string message;
    try {
        solve_requirements(scene, goal, sensors, sampler, co, est);
    } catch (const Error& e) {
        message = e.what();
    }
    MESSAGE(message);
    CHECK(ilp_test_strings::contains(message, "max_count"));
}

TEST_CASE("requirements: a luminaire aimed free is refused naming it (the LP search has no aim stage)") {
    const Scene scene = req_room();
    Goal goal = req_goal(R"([{"name": "floor", "material": "floor", "facing": "up", "maintained": 200}])", 60);
    goal.luminaires[0].aim = AimRule::Free;
    goal.luminaires[0].max_tilt_deg = 30;
    const SensorSet sensors = sample_sensors(scene, goal);
    CandidateOptions co;
    co.target_count = 200;
    ReqRoomEstimator est;
    CHECK_THROWS_WITH_AS(
        solve_requirements(scene, goal, sensors, [&](size_t r) { return req_check_sensors(scene, goal, r); }, co, est),
        doctest::Contains("luminaire 'downlight': \"aim\": \"free\" is not supported by requirement goals"), Error);
}

namespace {

// The box room's exact direct light, changed by adjust() and reported as light with
// interreflection (the GI tests' stand-ins for a path tracer).
class ReqGiEstimator : public ilp_test::BoxRoomProfiledEstimator {
public:
    explicit ReqGiEstimator(const char* name) {
        info_gi_.name = name;
        info_gi_.capabilities = ILP_CAP_EMISSION_PROFILES | ILP_CAP_GLOBAL_ILLUMINATION;
    }
    const EstimatorInfo& info() const override { return info_gi_; }
    void estimate_emission(const Vec3* lights, const LightEmission* emission, size_t light_count, size_t b, size_t e,
                           float* out, float* err) override {
        BoxRoomProfiledEstimator::estimate_emission(lights, emission, light_count, b, e, out, err);
        adjust(lights, light_count, e - b, out);
    }

protected:
    // out: light_count blocks of `sensors` x 3 values, per unit flux.
    virtual void adjust(const Vec3* lights, size_t light_count, size_t sensors, float* out) const = 0;

private:
    EstimatorInfo info_gi_;
};

// Plus the interreflection of an integrating sphere: a closed room of area A whose surfaces all
// reflect rho diffusely adds Phi rho / (A (1 - rho)) lx everywhere (the split-flux formula), for
// a light whose whole flux lands inside it.
class ReqSphereGiEstimator : public ReqGiEstimator {
public:
    static constexpr double kArea = 2 * (6 * 4 + 6 * 2.5 + 4 * 2.5), kRho = 0.5;
    ReqSphereGiEstimator() : ReqGiEstimator("box-room-sphere-gi") {}

protected:
    void adjust(const Vec3*, size_t light_count, size_t sensors, float* out) const override {
        const float add = float(kRho / (kArea * (1 - kRho)));
        for (size_t k = 0; k < light_count * sensors * 3; ++k) out[k] += add;
    }
};

}  // namespace

TEST_CASE_FIXTURE(FloorBrief, "requirements: with a GI estimator the design is re-solved on interreflected light, with fewer watts") {
    ReqSphereGiEstimator gi;
    gi.set_profiles(luminaire_profiles(goal.luminaires));
    const RequirementDesign direct = solve_requirements(scene, goal, sensors, sampler, co, est);
    RequirementOptions with_gi;
    with_gi.gi_estimator = &gi;
    const RequirementDesign d = solve_requirements(scene, goal, sensors, sampler, co, est, with_gi);
    MESSAGE("direct " << direct.design.lights.size() << " lights " << direct.power << " W; GI "
                      << d.design.lights.size() << " lights " << d.power << " W, " << d.gi_rounds
                      << " GI round(s), check Em " << d.check.regions[0].maintained << " U0 " << d.check.regions[0].uniformity);
    REQUIRE(d.gi);
    CHECK(!direct.gi);
    // The direct stage is the direct solve's design.
    CHECK(d.direct_power == doctest::Approx(direct.power));
    CHECK(d.direct_lights == direct.design.lights.size());
    // Compliant under the GI estimator at independent (4x, fresh) sensors.
    CHECK(d.check.compliant);
    CHECK(d.check.sensors == 4 * sensors.size());
    CHECK(d.check.regions[0].maintained >= 300 * (1 - 1e-6));
    // Interreflection adds rho / (A (1 - rho)) = 1/98 lx per lm everywhere: fewer watts are needed.
    CHECK(d.power < 0.9 * direct.power);
    CHECK(d.design.installed_watts == doctest::Approx(d.power));
    CHECK(d.design.lights.size() <= direct.design.lights.size());
    // The LP leans on the interreflected light: on direct light alone the GI design is short of Em.
    const SensorSet check = req_check_sensors(scene, goal, 9);
    const ComplianceReport on_direct = check_compliance(goal, check, sensor_irradiance(check, d.design.lights, est, goal.luminaires));
    const ComplianceReport on_gi = check_compliance(goal, check, sensor_irradiance(check, d.design.lights, gi, goal.luminaires));
    CHECK(on_direct.regions[0].maintained < 300);
    CHECK(on_gi.regions[0].maintained >= 300 * 0.99);
    // The lower bound on power: a mean of 375 lx needs 375 * 24 m^2 lm reaching the floor directly
    // plus 24 m^2 * Phi / 98 from the sphere, i.e. Phi >= 9000 / (eta + 24 / 98) for a direct share
    // eta <= 1 of the flux reaching the floor: at 100 lm/W at least 9000 / 1.245 / 100 W.
    CHECK(d.power >= 9000.0 / (1.0 + 24.0 / 98.0) / 100.0);
    // The lumen grid judged on the same GI estimator complies, with at least the LP's watts.
    RequirementOptions grid = with_gi;
    grid.method = "lumen-grid";
    const RequirementDesign g = solve_requirements(scene, goal, sensors, sampler, co, est, grid);
    MESSAGE("GI lumen grid: " << g.design.lights.size() << " lights, " << g.power << " W, compliant " << g.check.compliant);
    CHECK(g.gi);
    CHECK(g.check.compliant);
    CHECK(g.power >= d.power);
}

TEST_CASE_FIXTURE(FloorBriefU06, "requirements: an LP too large for CLP is refused with its sizes, the lumen grid stops where U0 stalls") {
    RequirementOptions small;
    small.max_lp_entries = 1000;
    CHECK_THROWS_WITH_AS(solve_requirements(scene, goal, sensors, sampler, co, est, small),
                         doctest::Contains("sensors"), Error);
    try {
        solve_requirements(scene, goal, sensors, sampler, co, est, small);
    } catch (const Error& e) {
        const std::string m = e.what();
        CHECK(m.find("candidates x 150 sensors") != std::string::npos);
        CHECK(m.find("too large") != std::string::npos);
    }
    // At U0 0.6 the grid of Lambertian downlights does not comply (its corners stay dark); it
    // stops growing once U0 no longer rises, rather than filling the ceiling.
    RequirementOptions grid;
    grid.method = "lumen-grid";
    const RequirementDesign g = solve_requirements(scene, goal, sensors, sampler, co, est, grid);
    const RequirementDesign d = solve_requirements(scene, goal, sensors, sampler, co, est);
    std::string notes;
    for (const std::string& n : g.notes) notes += n + "\n";
    MESSAGE("grid " << g.design.lights.size() << " lights " << g.power << " W compliant " << g.check.compliant << " U0 "
                    << g.check.regions[0].uniformity << "; LP " << d.design.lights.size() << " lights " << d.power
                    << " W compliant " << d.check.compliant << "\n" << notes);
    CHECK(d.check.compliant);
    CHECK(!g.check.compliant);
    CHECK(g.check.regions[0].uniformity < 0.6);
    CHECK(notes.find("did not rise with more lights") != std::string::npos);
    CHECK(g.design.lights.size() < 82);  // what the growth reached before the stall rule
    for (const Light& l : g.design.lights) CHECK(l.dimming == doctest::Approx(1.0));
}

TEST_CASE_FIXTURE(FloorBrief, "requirements: the coverage route's tree and LP-judged cut search give a compliant design below the grid") {
    RequirementOptions cov;
    cov.positions = "coverage";
    const RequirementDesign c = solve_requirements(scene, goal, sensors, sampler, co, est, cov);
    RequirementOptions elim;
    elim.positions = "elimination";
    const RequirementDesign e = solve_requirements(scene, goal, sensors, sampler, co, est, elim);
    const RequirementDesign b = solve_requirements(scene, goal, sensors, sampler, co, est);
    RequirementOptions grid;
    grid.method = "lumen-grid";
    const RequirementDesign g = solve_requirements(scene, goal, sensors, sampler, co, est, grid);
    std::string notes;
    for (const std::string& n : c.notes) notes += n + "\n";
    MESSAGE("coverage " << c.design.lights.size() << " lights " << c.power << " W, " << c.rounds << " round(s), U0 "
                        << c.check.regions[0].uniformity << "; elimination " << e.design.lights.size() << " lights "
                        << e.power << " W; best " << b.positions << " " << b.power << " W; grid " << g.power << " W; bound "
                        << c.relaxation_power << "\n" << notes);
    REQUIRE(c.routes.size() == 1);
    CHECK(c.positions == "coverage");
    CHECK(c.check.compliant);
    CHECK(c.check.sensors == 4 * sensors.size());
    CHECK(c.check.regions[0].maintained >= 300 * (1 - 1e-6));
    CHECK(c.check.regions[0].uniformity >= 0.4 - 1e-6);
    // The bound is the LP over every candidate, as the elimination's.
    CHECK(c.relaxation_power == doctest::Approx(e.relaxation_power).epsilon(1e-6));
    CHECK(c.power >= c.relaxation_power * (1 - 1e-9));
    CHECK(c.power < g.power);
    CHECK(notes.find("closed by the LP from the top") != std::string::npos);
    CHECK(notes.find("cut search by LP power") != std::string::npos);
    // Both routes run by default; the compliant one with the least power is kept.
    REQUIRE(b.routes.size() == 2);
    CHECK(b.check.compliant);
    double least = 1e300;
    for (const RequirementRoute& r : b.routes)
        if (r.compliant) least = std::min(least, r.power);
    CHECK(b.power == doctest::Approx(least));
    CHECK(b.power <= std::min(c.power, e.power) * (1 + 1e-9));
    CHECK(b.power < g.power);
}

namespace {

// Direct light, except that lights over the room's left half (x < 3 m) give only 60 % of it:
// a shade the direct estimator does not know of, so the direct design's lights there cannot
// meet the floor's mean at full output, and the GI re-solve has to add lights.
class ReqShadedGiEstimator : public ReqGiEstimator {
public:
    ReqShadedGiEstimator() : ReqGiEstimator("box-room-shaded") {}

protected:
    void adjust(const Vec3* lights, size_t light_count, size_t sensors, float* out) const override {
        for (size_t l = 0; l < light_count; ++l)
            if (lights[l].x < 3)
                for (size_t k = 0; k < sensors * 3; ++k) out[l * sensors * 3 + k] *= 0.6f;
    }
};

}  // namespace

TEST_CASE_FIXTURE(FloorBrief, "requirements: where the LP at the direct design's positions cannot close the GI check, lights are added") {
    ReqShadedGiEstimator gi;
    gi.set_profiles(luminaire_profiles(goal.luminaires));
    RequirementOptions with_gi;
    with_gi.gi_estimator = &gi;
    const RequirementDesign d = solve_requirements(scene, goal, sensors, sampler, co, est, with_gi);
    RequirementOptions fixed = with_gi;
    fixed.gi_add_candidates = false;
    const RequirementDesign f = solve_requirements(scene, goal, sensors, sampler, co, est, fixed);
    std::string notes;
    for (const std::string& n : d.notes) notes += n + "\n";
    MESSAGE("direct " << d.direct_lights << " lights " << d.direct_power << " W; GI with added candidates "
                      << d.design.lights.size() << " lights " << d.power << " W (" << d.gi_added << " added), compliant "
                      << d.check.compliant << "; at fixed positions compliant " << f.check.compliant << " "
                      << f.check.regions[0].failure << "\n" << notes);
    REQUIRE(d.gi);
    // At the direct design's positions the shaded half cannot be made up: not compliant.
    CHECK(!f.check.compliant);
    CHECK(f.gi_added == 0);
    // With candidates added the GI design complies at fresh check sensors, judged by the shaded estimator.
    CHECK(d.gi_added > 0);
    CHECK(d.check.compliant);
    CHECK(d.check.sensors == 4 * sensors.size());
    CHECK(d.check.regions[0].maintained >= 300 * (1 - 1e-6));
    CHECK(d.check.regions[0].uniformity >= 0.4 - 1e-6);
    // The shade costs light: more watts than the direct design, and lights it did not have.
    CHECK(d.power > d.direct_power);
    CHECK(notes.find("more candidates") != std::string::npos);
    const SensorSet check = req_check_sensors(scene, goal, 9);
    const ComplianceReport on_gi = check_compliance(goal, check, sensor_irradiance(check, d.design.lights, gi, goal.luminaires));
    CHECK(on_gi.regions[0].maintained >= 300 * 0.99);
}
