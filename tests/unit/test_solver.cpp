// solve() end to end on the synthetic two-room scene: known lights recovered, determinism across
// runs and thread counts, and the errors a bad problem must raise.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "ilp/error.hpp"
#include "ilp/solver.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;

namespace {

struct Problem {
    test::TwoRoomEstimator est;
    SensorSet sensors;
    std::vector<Vec3> cand;
    CandidateSet set;
    ContributionMatrix m;
    std::vector<Vec3> truth_pos;
    std::vector<Rgb> truth_flux;
};

void make(Problem& p, std::vector<Vec3> pos, std::vector<Rgb> flux, float cell = 0.4f) {
    p.sensors = test::floor_sensors(20, 15);
    p.cand = test::grid_candidates(cell);
    p.truth_pos = pos;
    p.truth_flux = flux;
    test::apply_lights(p.est, p.sensors, pos, flux);
    p.set = CandidateSet::from_positions(p.cand, test::room_bounds());
    p.m = test::contributions_of(p.est, p.cand, p.sensors);
}

double nearest(const std::vector<Vec3>& truth, Vec3 p) {
    double best = INFINITY;
    for (auto& t : truth) best = std::min(best, double(length(t - p)));
    return best;
}

}  // namespace

TEST_CASE("solver: recovers four known lights in two rooms and refinement reaches ~1 %") {
    Problem p;
    make(p, {{-2.1f, 2.63f, 1.7f}, {-1.3f, 2.71f, 4.4f}, {1.9f, 2.55f, 2.2f}, {2.6f, 2.6f, 4.9f}},
         {Rgb(40, 40, 40), Rgb(30, 30, 30), Rgb(50, 20, 20), Rgb(35, 35, 35)});
    SolveOptions o;
    o.threads = 2;
    LightDesign d = solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), o);
    MESSAGE("P_initial " << d.initial_light_count << ", " << d.lights.size() << " lights, error before refine "
                         << d.error_before_refine << " %, after " << d.error << " %; total "
                         << d.timings.back().seconds << " s");
    for (auto& c : d.cuts)
        if (c.light_count <= 8)
            MESSAGE("cut " << c.light_count << ": tree " << c.tree_error << " %, annealed " << c.annealed_error);
    CHECK(d.lights.size() >= 3);
    CHECK(d.lights.size() <= 5);
    CHECK(d.error < 2.0);
    CHECK(d.error <= d.error_before_refine + 1e-9);
    // The independent recomputation through the estimator agrees with the solver's bookkeeping.
    CHECK(design_error(p.sensors, d.lights, ColumnSource(p.est, p.sensors)) == doctest::Approx(d.error).epsilon(1e-3));
    // Total flux is physical: close to the truth's.
    for (int c = 0; c < 3; ++c) {
        double want = 0, got = 0;
        for (auto& f : p.truth_flux) want += f[c];
        for (auto& l : d.lights) got += l.flux[c];
        CHECK(got == doctest::Approx(want).epsilon(0.05));
    }
    if (d.lights.size() == 4)
        for (auto& l : d.lights) CHECK(nearest(p.truth_pos, l.position) < 0.3);
    // Timings name every stage.
    std::vector<std::string> stages;
    for (auto& t : d.timings) stages.push_back(t.stage);
    CHECK(stages == std::vector<std::string>{"nnls", "tree", "cut search", "refine", "total"});
}

TEST_CASE("solver: same seed gives the same design, whatever the thread count") {
    Problem p;
    make(p, {{-2.5f, 2.6f, 2.5f}, {2.2f, 2.6f, 3.3f}}, {Rgb(40, 40, 40), Rgb(20, 30, 40)}, 0.5f);
    SolveOptions o;
    o.seed = 42;
    o.threads = 1;
    LightDesign a = solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), o);
    o.threads = 2;
    LightDesign b = solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), o);
    LightDesign c = solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), o);
    REQUIRE(a.lights.size() == b.lights.size());
    REQUIRE(b.lights.size() == c.lights.size());
    for (size_t k = 0; k < a.lights.size(); ++k) {
        CHECK(a.lights[k].position == b.lights[k].position);
        CHECK(a.lights[k].flux == b.lights[k].flux);
        CHECK(b.lights[k].position == c.lights[k].position);
    }
    CHECK(a.error == b.error);
    REQUIRE(a.cuts.size() == b.cuts.size());
    for (size_t k = 0; k < a.cuts.size(); ++k) {
        CHECK(a.cuts[k].tree_error == b.cuts[k].tree_error);
        CHECK(a.cuts[k].convergence == b.cuts[k].convergence);
    }
}

TEST_CASE("solver: exact_lights and max_lights shape the answer") {
    Problem p;
    make(p, {{-2.1f, 2.63f, 1.7f}, {-1.3f, 2.71f, 4.4f}, {1.9f, 2.55f, 2.2f}, {2.6f, 2.6f, 4.9f}},
         {Rgb(40, 40, 40), Rgb(30, 30, 30), Rgb(50, 20, 20), Rgb(35, 35, 35)}, 0.5f);
    SolveOptions o;
    o.refine = false;
    o.exact_lights = 2;
    LightDesign d2 = solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), o);
    CHECK(d2.lights.size() <= 2);
    size_t annealed = 0;
    for (auto& c : d2.cuts) annealed += c.annealed_error >= 0;
    CHECK(annealed == 1);
    o.exact_lights = 0;
    o.max_lights = 3;
    LightDesign d3 = solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), o);
    CHECK(d3.lights.size() <= 3);
    CHECK(d3.error < d2.error + 1e-9);  // one room gets its second light
    for (auto& c : d3.cuts)
        if (c.light_count > 3) CHECK(c.annealed_error < 0);
    for (auto& c : d3.cuts) {
        CHECK(c.lights.size() == c.light_count);
        for (size_t i = 1; i < c.convergence.size(); ++i) CHECK(c.convergence[i] <= c.convergence[i - 1]);
    }
}

TEST_CASE("solver: bad problems raise ilp::Error naming the cause") {
    Problem p;
    make(p, {{-2.5f, 2.6f, 2.5f}, {2.2f, 2.6f, 3.3f}}, {Rgb(40, 40, 40), Rgb(20, 30, 40)}, 0.6f);
    SolveOptions o;
    o.refine = false;
    auto message = [&](auto fn) {
        try {
            fn();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK(message([&] { solve({}, p.set, p.m, ColumnSource(p.est, SensorSet{}), o); }).find("no sensors") != std::string::npos);
    SensorSet dark = p.sensors;
    for (auto& s : dark) s.target = Rgb(0.0f);
    CHECK(message([&] { solve(dark, p.set, p.m, ColumnSource(p.est, dark), o); }).find("every target is zero") != std::string::npos);
    SensorSet fewer(p.sensors.begin(), p.sensors.begin() + 10);
    CHECK(message([&] { solve(fewer, p.set, p.m, ColumnSource(p.est, fewer), o); }).find("contribution matrix") != std::string::npos);
    SolveOptions bad = o;
    bad.exact_lights = 5;
    bad.max_lights = 3;
    CHECK(message([&] { solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), bad); }).find("exceeds max_lights") != std::string::npos);
    bad = o;
    bad.eps_opt = 25;  // a percentage where a fraction is expected
    CHECK(message([&] { solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), bad); }).find("eps_opt") != std::string::npos);
    bad = o;
    bad.eps_improv = -0.1;
    CHECK(message([&] { solve(p.sensors, p.set, p.m, ColumnSource(p.est, p.sensors), bad); }).find("eps_improv") != std::string::npos);
    // Candidates that reach only the left room (as if the door were shut): the right room
    // (region 1) asks for light that nothing can give.
    ContributionMatrix shut = p.m;
    for (size_t j = 0; j < shut.candidates(); ++j)
        for (size_t i = 0; i < p.sensors.size(); ++i)
            if (p.sensors[i].region == 1)
                for (int c = 0; c < 3; ++c) shut.column(j)[3 * i + c] = 0;
    CHECK(message([&] { solve(p.sensors, p.set, shut, ColumnSource(p.est, p.sensors), o); }).find("region(s) 1 ") != std::string::npos);
    // A goal that keeps region 1 dark is fine.
    SensorSet left = p.sensors;
    for (auto& s : left)
        if (s.region == 1) s.target = Rgb(0.0f);
    CHECK(message([&] { solve(left, p.set, shut, ColumnSource(p.est, left), o); }) == "no error");
}
