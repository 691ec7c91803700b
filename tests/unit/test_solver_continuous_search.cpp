// The continuous search after refinement (solver/continuous_search): started from a refined
// configuration with too few lights, too many, or one light in the wrong room, on the synthetic
// two-room scene, it must reach the known four lights; with a fixed count it only relocates.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "solver/complement_search.hpp"
#include "solver/continuous_search.hpp"
#include "solver/refine.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;
using namespace ilp::solver;

namespace {

const std::vector<Vec3>& kTruth = test::four_light_positions();

struct Fixture : test::FourLightRooms {
    uint32_t nearest_candidate(Vec3 p) const {
        uint32_t best = 0;
        for (uint32_t j = 1; j < cand.size(); ++j)
            if (length(cand[j] - p) < length(cand[best] - p)) best = j;
        return best;
    }
};

double farthest_truth(const std::vector<Light>& lights) {
    double worst = 0;
    for (const Vec3& t : kTruth) {
        double best = INFINITY;
        for (const Light& l : lights) best = std::min(best, double(length(l.position - t)));
        worst = std::max(worst, best);
    }
    return worst;
}

ContinuousSearchResult run(Fixture& f, LeastSquaresSystem& sys, const ComplementSearch& search,
                           const std::vector<uint32_t>& start, bool fixed, RefineResult* refined_start = nullptr) {
    const ColumnSource source(f.est, f.sensors);
    RefineOptions ro;
    LightConfiguration c = fit_configuration(sys, start);
    RefineResult r = refine_positions(sys, f.set, source, c, ro);
    if (refined_start) *refined_start = r;
    ContinuousSearchOptions o;
    o.fixed_count = fixed;
    o.trial.sweeps = 2;
    o.trial.evaluations_per_light = 40;
    o.trial.joint_iterations = 10;
    o.final_refine = ro;
    ContinuousSearchResult out = continuous_search(sys, search, f.set, source, r, o);
    MESSAGE(start.size() << " lights at " << r.error << " % -> " << out.refined.lights.size() << " lights at "
                         << out.refined.error << " % (" << out.trials << " trials: " << out.pruned << " pruned, "
                         << out.relocated << " relocated, " << out.grown << " grown)");
    return out;
}

}  // namespace

TEST_CASE("solver: continuous search grows, prunes and relocates to the known lights") {
    Fixture f;
    LeastSquaresSystem sys(f.m, f.sensors, 2);
    ComplementSearch search(sys);
    const uint32_t a = f.nearest_candidate(kTruth[0]), b = f.nearest_candidate(kTruth[1]),
                   c = f.nearest_candidate(kTruth[2]), d = f.nearest_candidate(kTruth[3]);

    SUBCASE("too few lights: one per room") {
        ContinuousSearchResult r = run(f, sys, search, {a, c}, false);
        CHECK(r.refined.lights.size() == 4);
        CHECK(r.grown >= 2);
        CHECK(r.refined.error < 0.5);
        CHECK(farthest_truth(r.refined.lights) < 0.2);
    }
    SUBCASE("too many lights: the four and two low ones near the floor") {
        const uint32_t low1 = f.nearest_candidate({-3.0f, 1.2f, 0.6f}), low2 = f.nearest_candidate({3.2f, 1.2f, 5.5f});
        ContinuousSearchResult r = run(f, sys, search, {a, b, c, d, low1, low2}, false);
        CHECK(r.refined.lights.size() == 4);
        CHECK(r.refined.error < 0.5);
        CHECK(farthest_truth(r.refined.lights) < 0.2);
    }
    SUBCASE("fixed count: one light in the wrong room is moved, the count stays") {
        const uint32_t wrong = f.nearest_candidate({-3.0f, 2.6f, 5.0f});
        RefineResult start;
        ContinuousSearchResult r = run(f, sys, search, {a, b, c, wrong}, true, &start);
        CHECK(r.refined.lights.size() == 4);
        CHECK(r.pruned == 0);
        CHECK(r.grown == 0);
        CHECK(r.refined.error <= start.error);
        CHECK(r.refined.error < 0.5);
        CHECK(farthest_truth(r.refined.lights) < 0.2);
    }
    // The bookkeeping agrees with the lights it reports.
    SUBCASE("placed lights match the reported lights") {
        ContinuousSearchResult r = run(f, sys, search, {a, c}, false);
        REQUIRE(r.refined.placed.size() == r.refined.lights.size());
        for (size_t l = 0; l < r.refined.lights.size(); ++l)
            CHECK(length(r.refined.placed.position[l] - r.refined.lights[l].position) == 0);
        std::vector<Rgb3> fa;
        CHECK(fit_placed(sys, r.refined.placed, fa) == doctest::Approx(r.refined.error).epsilon(1e-6));
    }
}
