// The comparison methods on the synthetic two-room problem (test_solver_fixture.hpp): exact
// visibility through one door, targets from known lights, so every number is checkable.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "ilp/error.hpp"
#include "ilp/solver.hpp"
#include "solver/baselines/baselines.hpp"
#include "solver/baselines/method_dispatch.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/light_configuration.hpp"
#include "unit/test_solver_fixture.hpp"

namespace {

using namespace ilp;
using ilp::test::TwoRoomEstimator;

struct Problem {
    TwoRoomEstimator est;
    SensorSet sensors;
    std::vector<Vec3> positions;
    CandidateSet candidates;
    ContributionMatrix matrix;
    std::vector<Vec3> truth;
};

// Lights at grid cells, far apart: two in the left room, one in the right.
void make_problem(Problem& p, float cell = 0.5f) {
    p.sensors = test::floor_sensors(16, 12);
    p.positions = test::grid_candidates(cell);
    Bounds tight;
    for (const Vec3& q : p.positions) tight.extend(q);
    // The domain is the candidates' own bounding box, so some coarse cell centres fall outside
    // it and the methods must fall back to admissible points.
    p.candidates = CandidateSet::from_positions(p.positions, tight);
    auto nearest = [&](Vec3 want) {
        Vec3 best = p.positions[0];
        for (const Vec3& q : p.positions)
            if (length(q - want) < length(best - want)) best = q;
        return best;
    };
    p.truth = {nearest({-3.0f, 1.3f, 1.0f}), nearest({-1.2f, 1.3f, 5.0f}), nearest({2.8f, 1.3f, 3.0f})};
    test::apply_lights(p.est, p.sensors, p.truth, {Rgb(40.0f), Rgb(25.0f), Rgb(60.0f, 50.0f, 30.0f)});
    p.matrix = test::contributions_of(p.est, p.positions, p.sensors);
}

bool has_light_at(const LightDesign& d, Vec3 q, float tol) {
    return std::any_of(d.lights.begin(), d.lights.end(), [&](const Light& l) { return length(l.position - q) <= tol; });
}

void check_error_is_recomputed(const LightDesign& d, Problem& p) {
    const double again = design_error(p.sensors, d.lights, ColumnSource(p.est, p.sensors));
    CHECK(d.error == doctest::Approx(again).epsilon(1e-6));
}

}  // namespace

TEST_CASE("baselines: greedy recovers three well-separated lights exactly") {
    // Its second pick is a high corner light serving both left-room lights at once; the fourth
    // step adds the last true light and NNLS then gives that corner light zero flux, so the
    // design holds exactly the three true lights. (A greedy choice is never removed, only
    // zeroed: that is why the step count exceeds the light count.)
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "greedy";
    LightDesign d = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(d.method == "greedy");
    REQUIRE(d.lights.size() == 3);
    for (const Vec3& t : p.truth) CHECK(has_light_at(d, t, 1e-4f));
    CHECK(d.error < 1e-2);
    check_error_is_recomputed(d, p);
    // The fluxes come back too (RGB, per light).
    for (const Light& l : d.lights)
        if (length(l.position - p.truth[2]) < 1e-4f) {
            CHECK(l.flux.r == doctest::Approx(60.0f).epsilon(1e-3));
            CHECK(l.flux.b == doctest::Approx(30.0f).epsilon(1e-3));
        }
    // Step records: k = 1 .. 4 taken, the 5th and 6th failed the eps_improv test (patience 2).
    REQUIRE(d.cuts.size() == 6);
    CHECK(d.cuts[0].light_count == 1);
    for (size_t k = 1; k < 4; ++k) CHECK(d.cuts[k].tree_error < d.cuts[k - 1].tree_error);
    CHECK(d.cuts[2].tree_error > 5.0);   // three picks, one of them wrong
    CHECK(d.cuts[3].tree_error < 1e-2);
}

TEST_CASE("baselines: greedy honours max_lights and exact_lights") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "greedy";
    o.max_lights = 2;
    LightDesign d = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(d.lights.size() == 2);
    CHECK(d.error > 5.0);  // one of three rooms' lights is missing
    o.max_lights = 0;
    o.exact_lights = 5;
    // An exact fit leaves any light beyond the three at zero flux: five cannot be met, and the
    // method says so rather than returning fewer.
    CHECK_THROWS_WITH_AS(solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o),
                         doctest::Contains("exact_lights 5 cannot be met"), Error);
}

TEST_CASE("baselines: nnls-threshold with k = the true count finds the true lights") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "nnls-threshold";
    o.exact_lights = 3;
    LightDesign d = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(d.method == "nnls-threshold");
    REQUIRE(d.lights.size() == 3);
    for (const Vec3& t : p.truth) CHECK(has_light_at(d, t, 1e-4f));
    CHECK(d.error < 1e-2);
    CHECK(d.initial_light_count >= 3);
    check_error_is_recomputed(d, p);

    // Without a prescribed count, the eps_improv rule stops at the true count (a 4th light
    // cannot improve an exact fit by 10 %).
    o.exact_lights = 0;
    d = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(d.lights.size() == 3);
    CHECK(d.error < 1e-2);
}

TEST_CASE("baselines: nnls-threshold keeps too few lights well only when they are the strong ones") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "nnls-threshold";
    o.exact_lights = 1;
    LightDesign d = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    REQUIRE(d.lights.size() == 1);
    // The strongest is the brightest true light (right room, 140 total flux).
    CHECK(length(d.lights[0].position - p.truth[2]) < 1e-4f);
    CHECK(d.error > 20.0);
}

TEST_CASE("baselines: hld returns a valid design that respects admissible()") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "hld";
    p.est.calls = 0;
    LightDesign d = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(d.method == "hld");
    CHECK(d.estimator == "two-room");
    REQUIRE(!d.lights.empty());
    for (const Light& l : d.lights) {
        CHECK(p.candidates.admissible(l.position));
        for (int c = 0; c < 3; ++c) CHECK((std::isfinite(l.flux[c]) && l.flux[c] >= 0));
    }
    check_error_is_recomputed(d, p);
    // Coarse levels and moved lights are off the grid: they went through the estimator.
    CHECK(p.est.calls > 0);
    // Traversal: light counts grow cut by cut; every cut was optimised; the answer is the cut
    // before the first one that improved by less than the ratio 1.1.
    REQUIRE(!d.cuts.empty());
    for (size_t c = 1; c < d.cuts.size(); ++c) CHECK(d.cuts[c].light_count > d.cuts[c - 1].light_count);
    for (const CutRecord& c : d.cuts) CHECK(c.annealed_error <= c.tree_error + 1e-9);
    size_t chosen = d.cuts.size();
    for (size_t c = 0; c < d.cuts.size(); ++c)
        if (d.cuts[c].annealed_error == d.error_before_refine) chosen = c;
    REQUIRE(chosen < d.cuts.size());
    for (size_t c = 1; c <= chosen; ++c)
        CHECK(d.cuts[c - 1].annealed_error / std::max(d.cuts[c].annealed_error, 1e-12) >= 1.1);
    if (chosen + 1 < d.cuts.size())
        CHECK(d.cuts[chosen].annealed_error / std::max(d.cuts[chosen + 1].annealed_error, 1e-12) < 1.1);
    // Three lights with exact visibility and a grid that holds them: the 5 % pruning keeps the
    // true cells and the hierarchy lands on them.
    CHECK(d.error < 1.0);
    CHECK(d.lights.size() == 3);
    const auto has = [&](const std::string& key) {
        return std::any_of(d.options.begin(), d.options.end(), [&](const auto& kv) { return kv.first == key; });
    };
    CHECK(has("weak_threshold"));
    CHECK(has("level 0"));
}

TEST_CASE("baselines: hld prunes weak lights level by level") {
    Problem p;
    make_problem(p, 0.25f);  // 4x finer grid: two coarse levels above it
    SolveOptions o;
    o.method = "hld";
    solver::baselines::HldOptions h;
    h.levels = 2;
    LightDesign d = solver::baselines::solve_hld(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o, {}, h);
    std::vector<std::string> levels;
    for (const auto& kv : d.options)
        if (kv.first.rfind("level ", 0) == 0 && kv.first != "levels") levels.push_back(kv.second);
    REQUIRE(levels.size() == 3);
    // Each level keeps fewer lights than it tried (the 5 % rule removes some).
    for (const std::string& s : levels) {
        size_t tried = std::stoul(s), kept = std::stoul(s.substr(s.find(", ") + 2));
        CHECK(kept <= tried);
        CHECK(kept >= 1);
    }
    CHECK(d.initial_light_count >= d.lights.size());
    check_error_is_recomputed(d, p);
}

TEST_CASE("baselines: bad options and unknown methods are refused with the method's name") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "simplex";
    CHECK_THROWS_WITH_AS(solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o),
                         doctest::Contains("unknown method 'simplex'"), Error);
    CHECK(solver::is_baseline_method("hld"));
    CHECK(!solver::is_baseline_method("coverage"));
    o.method = "greedy";
    o.eps_improv = 1.5;
    CHECK_THROWS_WITH_AS(solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o),
                         doctest::Contains("greedy"), Error);
    o.eps_improv = 0.1;
    o.method = "hld";
    o.exact_lights = 3;
    CHECK_THROWS_WITH_AS(solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o),
                         doctest::Contains("exact_lights"), Error);
    o.exact_lights = 0;
    o.method = "nnls-threshold";
    SensorSet dark = p.sensors;
    for (Sensor& s : dark) s.target = Rgb(0.0f);
    CHECK_THROWS_WITH_AS(solver::solve_baseline(dark, p.candidates, p.matrix, ColumnSource(p.est, dark), o),
                         doctest::Contains("nothing to light"), Error);
}

TEST_CASE("baselines: hld measures weak lights against the level's total") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "hld";
    solver::baselines::HldOptions h;
    // Three lights share the goal (25-45 % each), so at 50 % of the total no light is strong
    // enough: the method keeps the strongest one instead of failing, and ends with one light.
    h.weak_threshold = 0.5;
    LightDesign d = solver::baselines::solve_hld(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o, {}, h);
    CHECK(d.initial_light_count == 1);
    CHECK(d.lights.size() == 1);
    CHECK(d.error > 30.0);
    // Measured against the strongest light (the weakest true light delivers about half of
    // what the strongest does), a 20 % bar keeps all three true cells.
    h.weak_of_total = false;
    h.weak_threshold = 0.2;
    d = solver::baselines::solve_hld(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o, {}, h);
    CHECK(d.initial_light_count >= 3);
    CHECK(d.error < 1.0);
}

namespace {

// The two-room problem with three lights whose gains come in the order the patience rule is
// for: the bright right-room light first, then one of two equal left-room lights (a modest
// relative gain: the other still misses), then the second (the error falls to zero).
void make_patience_problem(Problem& p) {
    make_problem(p);
    test::apply_lights(p.est, p.sensors, p.truth, {Rgb(9.0f), Rgb(9.0f), Rgb(80.0f)});
}

// A goal no few lights meet exactly: uniform light on the whole floor.
void make_uniform_problem(Problem& p) {
    make_problem(p);
    for (Sensor& s : p.sensors) s.target = Rgb(1.0f);
}

LightDesign run_method(Problem& p, SolveOptions o, const std::string& method) {
    o.method = method;
    return solve(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
}

}  // namespace

TEST_CASE("baselines: every method's own stopping rule has the coverage solver's patience") {
    Problem p;
    make_patience_problem(p);
    // The precondition, measured on the true lights in greedy's order: the second light gains
    // less than eps_improv, the third almost everything.
    solver::LeastSquaresSystem system(p.matrix, p.sensors, 1);
    auto index_of = [&](Vec3 q) {
        for (uint32_t j = 0; j < p.positions.size(); ++j)
            if (length(p.positions[j] - q) < 1e-6f) return j;
        return uint32_t(0);
    };
    const uint32_t a = index_of(p.truth[2]), b = index_of(p.truth[0]), c = index_of(p.truth[1]);
    const double e1 = solver::fit_configuration(system, {a}).error;
    const double e2 = solver::fit_configuration(system, {a, b}).error;
    const double e3 = solver::fit_configuration(system, {a, b, c}).error;
    SolveOptions o;
    o.eps_improv = 0.5;
    MESSAGE("true-light errors: " << e1 << " " << e2 << " " << e3);
    REQUIRE((e1 - e2) / e1 < o.eps_improv);
    REQUIRE(e3 < 1e-2);

    for (const std::string method : {"greedy", "nnls-threshold", "greedy+refine", "coverage"}) {
        CAPTURE(method);
        o.improv_patience = 2;
        const LightDesign d = run_method(p, o, method);
        CHECK(d.lights.size() == 3);
        CHECK(d.error < 0.5);
        for (const Vec3& t : p.truth) CHECK(has_light_at(d, t, 0.3f));
    }
    // Without patience the grid-only baselines stop after one light (the test can fail).
    for (const std::string method : {"greedy", "nnls-threshold"}) {
        CAPTURE(method);
        o.improv_patience = 1;
        const LightDesign d = run_method(p, o, method);
        CHECK(d.lights.size() == 1);
        CHECK(d.error > 10.0);
    }
}

TEST_CASE("baselines: --lights k returns k lights from every method, or says why not") {
    Problem p;
    make_uniform_problem(p);
    SolveOptions o;
    o.refine_sweeps = 2;
    for (size_t k : {2u, 5u, 8u})
        for (const std::string method : {"greedy", "nnls-threshold", "greedy+refine", "coverage"}) {
            CAPTURE(method);
            CAPTURE(k);
            o.exact_lights = k;
            const LightDesign d = run_method(p, o, method);
            CHECK(d.lights.size() == k);
            for (const Light& l : d.lights) CHECK(std::max({l.flux.r, l.flux.g, l.flux.b}) > 0.0f);
            CHECK(d.options.size() > 0);
        }
    o.exact_lights = 4;
    CHECK_THROWS_WITH_AS(run_method(p, o, "hld"), doctest::Contains("exact_lights is not supported"), Error);
}

TEST_CASE("baselines: hld's weak-light threshold is an option, recorded in the design") {
    Problem p;
    make_problem(p);
    SolveOptions o;
    o.method = "hld";
    auto recorded = [](const LightDesign& d) {
        for (const auto& kv : d.options)
            if (kv.first == "weak_threshold") return kv.second;
        return std::string();
    };
    o.hld_weak_threshold = 0.3;
    const LightDesign strict = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(recorded(strict) == "0.3");
    o.hld_weak_threshold = 0.01;
    const LightDesign loose = solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o);
    CHECK(recorded(loose) == "0.01");
    // A stricter threshold prunes more of the sampled lights.
    CHECK(strict.initial_light_count < loose.initial_light_count);
    o.hld_weak_threshold = 1.5;
    CHECK_THROWS_WITH_AS(solver::solve_baseline(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o),
                         doctest::Contains("weak_threshold"), Error);
}

TEST_CASE("baselines: hld's traversal has the same patience, and keeps its best cut") {
    // Cuts of 1, 4, 12, 34, 48 lights at 51, 20, 4.2, 2.0, 1.6 %; with an improvement ratio of 3
    // the second cut falls short (2.6x) and the third pays (12x against the best so far).
    Problem p;
    make_uniform_problem(p);
    SolveOptions o;
    solver::baselines::HldOptions h;
    h.weak_threshold = 0.002;
    h.improvement_ratio = 3.0;
    o.improv_patience = 1;
    const LightDesign one = solver::baselines::solve_hld(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o, {}, h);
    o.improv_patience = 2;
    const LightDesign two = solver::baselines::solve_hld(p.sensors, p.candidates, p.matrix, ColumnSource(p.est, p.sensors), o, {}, h);
    REQUIRE(two.cuts.size() >= 3);
    CHECK(two.cuts[0].annealed_error / two.cuts[1].annealed_error < h.improvement_ratio);
    CHECK(two.cuts[0].annealed_error / two.cuts[2].annealed_error >= h.improvement_ratio);
    CHECK(one.cuts.size() == 2);  // stopped at the first miss, kept the one-light cut
    CHECK(one.lights.size() == 1);
    CHECK(two.cuts.size() > 3);   // went on past the third
    CHECK(two.lights.size() == two.cuts[2].annealed_lights.size());
    CHECK(two.error_before_refine == doctest::Approx(two.cuts[2].annealed_error));
    CHECK(two.error < 0.5 * one.error);
}
