// The refinement's screened simplex (RefineOptions::screen): trial points bracketed by an
// incremental NNLS of the moving light, the full NNLS solved only where a bracket does not settle a
// comparison. The screened search must make exactly the moves of the unscreened one: the same
// simplex results on an objective with known brackets, and bit-identical refined designs on the
// synthetic two-room scene.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "solver/nelder_mead.hpp"
#include "solver/refine.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;
using namespace ilp::solver;

namespace {

// A bumpy bowl with plateaus (exact ties) and a wall, so that ties, shrinks and +inf all occur.
double bowl(Vec3 p) {
    if (p.x > 3.5f) return INFINITY;
    const double d = double(length(p - Vec3{1.3f, 2.1f, 2.7f}));
    const double v = d * d + 0.05 * std::sin(7.0 * double(p.x)) * std::cos(5.0 * double(p.z));
    return v < 0.02 ? 0.02 : v;
}

// bowl() behind brackets of a chosen relative width, placed off-centre (lo = v - w u, hi = v + w (1 - u)
// for a pseudo-random u), counting the exact values asked for.
class BracketedBowl final : public ScreenedObjective {
public:
    explicit BracketedBowl(double width) : width_(width) {}
    ScreenedValue screen(Vec3 p) override {
        const double v = bowl(p);
        points_.push_back(p);
        ++screens;
        if (!std::isfinite(v)) return ScreenedValue::known(v);
        state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
        const double u = double(state_ >> 11) / 9007199254740992.0;
        const double w = width_ * std::fabs(v);
        return {v - w * u, v + w * (1 - u), false, points_.size() - 1};
    }
    double exact(size_t id) override {
        ++exacts;
        return bowl(points_[id]);
    }
    size_t screens = 0, exacts = 0;

private:
    double width_;
    uint64_t state_ = 12345;
    std::vector<Vec3> points_;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

using ScreenScene = test::FourLightRooms;

}  // namespace

TEST_CASE("refine screen: the screened simplex makes the exact simplex's moves, whatever the bracket widths") {
    const CandidateSet set = CandidateSet::from_positions(test::grid_candidates(0.4f), test::room_bounds());
    const std::vector<Vec3> starts = {{-1.0f, 1.5f, 1.0f}, {2.9f, 2.5f, 4.5f}, {1.2f, 2.0f, 2.6f}, {0.0f, 0.5f, 5.0f}};
    size_t resolved_narrow = 0, screened_narrow = 0;
    for (const Vec3& s : starts)
        for (double width : {1e-12, 1e-6, 1e-3, 0.3, 3.0}) {
            for (float step : {0.05f, 0.4f, 1.2f}) {
                const LightMove plain = simplex_move(set, s, bowl(s), step, 60, [](Vec3 p) { return bowl(p); });
                BracketedBowl screened_bowl(width);
                const LightMove screened = simplex_move(set, s, bowl(s), step, 60, screened_bowl);
                CHECK(plain.best == screened.best);
                CHECK(same_bits(plain.nm.value, screened.nm.value));
                CHECK(plain.nm.index == screened.nm.index);
                CHECK(plain.nm.evaluations == screened.nm.evaluations);
                CHECK(screened_bowl.screens == plain.nm.evaluations);
                if (width == 1e-12) {
                    resolved_narrow += screened_bowl.exacts;
                    screened_narrow += screened_bowl.screens;
                }
            }
        }
    // Narrow brackets settle most comparisons (only ties and the stopping test's edge need the values).
    MESSAGE(resolved_narrow << " exact values of " << screened_narrow << " screened points (brackets 1e-12 wide)");
    CHECK(resolved_narrow * 2 < screened_narrow);
}

TEST_CASE("refine screen: screened and unscreened refinement give the same design bit for bit") {
    ScreenScene f;
    LeastSquaresSystem sys(f.m, f.sensors, 1);
    const ColumnSource source(f.est, f.sensors);
    const std::vector<std::vector<uint32_t>> starts = {{5, 40, 90, 130}, {12, 77, 150}, {3, 30, 60, 95, 120, 140, 160}};
    size_t screened_total = 0, exact_total = 0;
    for (const auto& raw : starts) {
        std::vector<uint32_t> start;
        for (uint32_t j : raw) start.push_back(j % uint32_t(f.cand.size()));
        const LightConfiguration c = fit_configuration(sys, start);
        RefineOptions on, off;
        off.screen = false;
        const RefineResult a = refine_positions(sys, f.set, source, c, on);
        const RefineResult b = refine_positions(sys, f.set, source, c, off);
        MESSAGE(start.size() << " lights: " << b.error << " % -> " << a.error << " %, " << a.exact_trials << " exact of "
                             << a.screened_trials << " screened points");
        CHECK(same_bits(a.error, b.error));
        CHECK(a.estimator_calls == b.estimator_calls);
        REQUIRE(a.lights.size() == b.lights.size());
        for (size_t i = 0; i < a.lights.size(); ++i) {
            CHECK(a.lights[i].position == b.lights[i].position);
            for (int ch = 0; ch < 3; ++ch) CHECK(same_bits(a.flux[i][size_t(ch)], b.flux[i][size_t(ch)]));
        }
        REQUIRE(a.sweep_errors.size() == b.sweep_errors.size());
        for (size_t i = 0; i < a.sweep_errors.size(); ++i) CHECK(same_bits(a.sweep_errors[i], b.sweep_errors[i]));
        CHECK(b.screened_trials == 0);
        screened_total += a.screened_trials;
        exact_total += a.exact_trials;
    }
    // The screen does its job: most trial points never need the full NNLS.
    CHECK(screened_total > 0);
    CHECK(exact_total * 2 < screened_total);
}
