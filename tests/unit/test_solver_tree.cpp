// The light tree (paper §3.4): invariants of every level, on the synthetic two-room scene.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "solver/complement_search.hpp"
#include "solver/light_tree.hpp"
#include "solver/nnls.hpp"
#include "random/random.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;
using namespace ilp::solver;

TEST_CASE("solver: light tree records every level with lights drawn from the candidates") {
    test::TwoRoomEstimator est;
    SensorSet sensors = test::floor_sensors(20, 15);
    std::vector<Vec3> cand = test::grid_candidates(0.4f);
    // Four lights off the grid, two per room, one of them reddish.
    test::apply_lights(est, sensors, {{-2.1f, 2.63f, 1.7f}, {-1.3f, 2.71f, 4.4f}, {1.9f, 2.55f, 2.2f}, {2.6f, 2.6f, 4.9f}},
                       {Rgb(40, 40, 40), Rgb(30, 30, 30), Rgb(50, 20, 20), Rgb(35, 35, 35)});
    ContributionMatrix m = test::contributions_of(est, cand, sensors);
    LeastSquaresSystem sys(m, sensors, 2);
    auto t0 = std::chrono::steady_clock::now();
    SparseSolution init = nnls_all(sys, {});
    LightConfiguration P;
    double amax = 0;
    for (auto& a : init.a) amax = std::max({amax, a[0], a[1], a[2]});
    for (size_t k = 0; k < init.index.size(); ++k)
        if (std::max({init.a[k][0], init.a[k][1], init.a[k][2]}) > 1e-3 * amax) {
            P.lights.push_back(init.index[k]);
            P.a.push_back(init.a[k]);
        }
    P = fit_configuration(sys, P.lights, &P);
    auto t1 = std::chrono::steady_clock::now();
    ComplementSearch search(sys);
    std::vector<LightConfiguration> levels = build_light_tree(sys, search, P);
    auto t2 = std::chrono::steady_clock::now();
    MESSAGE("candidates " << cand.size() << ", P_initial " << P.lights.size() << " lights, error "
                          << P.error << " %; nnls " << std::chrono::duration<double>(t1 - t0).count()
                          << " s, tree " << std::chrono::duration<double>(t2 - t1).count() << " s, "
                          << search.queries() << " queries, " << 1e3 * search.seconds() / search.queries()
                          << " ms/query");
    REQUIRE(levels.size() == P.lights.size());
    for (size_t k = 0; k < levels.size(); ++k) {
        CHECK(levels[k].lights.size() == k + 1);
        std::set<uint32_t> unique(levels[k].lights.begin(), levels[k].lights.end());
        CHECK(unique.size() == levels[k].lights.size());
        for (uint32_t j : levels[k].lights) CHECK(j < cand.size());
        for (auto& a : levels[k].a)
            for (double v : a) CHECK(v >= 0);
        CHECK(levels[k].error >= 0);
        CHECK(levels[k].error <= 100.0 + 1e-9);
        // The tree refits incrementally (one factor kept across levels): every level must still be
        // the NNLS optimum of its lights.
        CHECK(levels[k].error == doctest::Approx(fit_configuration(sys, levels[k].lights).error).epsilon(1e-6));
    }
    // NNLS over all candidates is the best any subset can do; one light cannot light two rooms.
    double full = sys.relative_error(sys.squared_error(init.index, init.a));
    CHECK(full < 2.0);  // off-grid lights: the grid itself costs a little
    CHECK(P.error == doctest::Approx(full).epsilon(0.02));
    CHECK(levels[0].error > levels[3].error);
    CHECK(levels[0].error > 40.0);
    MESSAGE("tree errors: 1 light " << levels[0].error << " %, 2: " << levels[1].error << " %, 4: "
                                    << levels[3].error << " %, 8: " << levels[std::min<size_t>(7, levels.size() - 1)].error);
    CHECK(levels[3].error < 15.0);
}

TEST_CASE("solver: complement prefilter agrees with the exact scan, whatever the thread count") {
    test::TwoLightRooms f;
    LeastSquaresSystem sys1(f.m, f.sensors, 1), sys2(f.m, f.sensors, 2);
    ComplementSearchOptions o1, o2;
    o1.prefilter_dims = o2.prefilter_dims = 48;
    o1.threads = 1;
    o2.threads = 2;
    ComplementSearch exact(sys1), pre1(sys1, o1), pre2(sys2, o2);
    CHECK(pre1.dims() == 48);
    ilp::random::Random rng(9);
    size_t agree = 0;
    const size_t queries = 30;
    for (size_t q = 0; q < queries; ++q) {
        std::vector<uint32_t> set;
        for (int k = 0; k < 3; ++k) set.push_back(uint32_t(rng.below(f.cand.size())));
        std::sort(set.begin(), set.end());
        set.erase(std::unique(set.begin(), set.end()), set.end());
        LightConfiguration c = fit_configuration(sys1, set);
        std::vector<float> r = sys1.residual(c.lights, c.a);
        std::vector<uint32_t> a = exact.query(r, 8, set), b = pre1.query(r, 8, set), b2 = pre2.query(r, 8, set);
        CHECK(b == b2);
        for (uint32_t j : b) CHECK(!std::binary_search(set.begin(), set.end(), j));
        agree += a[0] == b[0];
    }
    // Re-ranking exactly makes the prefilter's best the true best nearly always.
    CHECK(agree >= queries - 2);
}

TEST_CASE("solver: a complement shortlist answers a query with one more exclusion as the full query does") {
    test::TwoLightRooms f;
    LeastSquaresSystem sys(f.m, f.sensors, 2);
    ComplementSearchOptions o;
    o.prefilter_dims = 48;
    o.rerank = 20;  // small, so the dropped light is often inside the shortlist and often not
    ComplementSearch exact(sys), pre(sys, o);
    ilp::random::Random rng(17);
    size_t inside = 0, cases = 0;
    for (size_t q = 0; q < 20; ++q) {
        std::vector<uint32_t> rest;
        for (int k = 0; k < 3; ++k) rest.push_back(uint32_t(rng.below(f.cand.size())));
        std::sort(rest.begin(), rest.end());
        rest.erase(std::unique(rest.begin(), rest.end()), rest.end());
        LightConfiguration c = fit_configuration(sys, rest);
        const std::vector<float> r = sys.residual(c.lights, c.a);
        for (const ComplementSearch* s : {&exact, &pre}) {
            const ComplementShortlist list = s->shortlist(r, 8, rest);
            // Extras: the full query's own best few (inside the shortlist) and random others.
            std::vector<uint32_t> extras = s->query(r, 3, rest);
            for (int t = 0; t < 3; ++t) extras.push_back(uint32_t(rng.below(f.cand.size())));
            for (uint32_t extra : extras) {
                if (std::binary_search(rest.begin(), rest.end(), extra)) continue;
                std::vector<uint32_t> exclude = rest;
                exclude.insert(std::upper_bound(exclude.begin(), exclude.end(), extra), extra);
                const std::vector<uint32_t> want = s->query(r, 8, exclude), got = s->query(list, r, extra);
                CHECK(got == want);
                CHECK(std::find(got.begin(), got.end(), extra) == got.end());
                ++cases;
                if (s == &pre)
                    for (const auto& e : list.top) inside += e.second == extra;
            }
        }
    }
    CHECK(cases >= 150);
    CHECK(inside >= 20);  // the branch where the dropped light was in the shortlist ran
}

TEST_CASE("solver: the complement prefilter's scores are exact when the columns span at most d dimensions") {
    // 700 candidates over 220 sensors whose columns mix 12 patterns, each lit on a random third
    // of the sensors (the rest exact zeros, as shadows leave them), the channels unequal, the
    // weights unequal: a 12-dimensional span inside d = 40 (one whole 32-wide panel and one
    // padded one), sampled with stride 4 for the basis (700 >= 8 d). The prefilter's scores of
    // its shortlist must then be the exact cosine scores, up to float rounding.
    ilp::random::Random rng(23);
    const size_t ns = 220, nl = 700, patterns = 12, d = 40;
    std::vector<std::vector<float>> pattern(patterns, std::vector<float>(3 * ns, 0.0f));
    for (auto& p : pattern)
        for (size_t i = 0; i < ns; ++i)
            if (rng.below(3) == 0)
                for (size_t c = 0; c < 3; ++c) p[3 * i + c] = float(0.2 + rng.uniform()) * float(1 + c);
    ContributionMatrix m(nl, ns);
    for (size_t j = 0; j < nl; ++j) {
        float* col = m.column(j);
        for (size_t p = 0; p < patterns; ++p) {
            if (rng.below(4) != 0) continue;
            const float a = float(rng.uniform());
            for (size_t e = 0; e < 3 * ns; ++e) col[e] += a * pattern[p][e];
        }
    }
    SensorSet sensors(ns);
    for (size_t i = 0; i < ns; ++i) {
        sensors[i].target = Rgb(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()));
        sensors[i].weight = float(0.5 + rng.uniform());
    }
    LeastSquaresSystem sys(m, sensors, 2);
    ComplementSearchOptions o;
    o.prefilter_dims = d;
    ComplementSearch pre(sys, o);
    REQUIRE(pre.dims() == d);
    const std::vector<float>& w3 = sys.weights3();
    size_t compared = 0;
    for (size_t q = 0; q < 6; ++q) {
        std::vector<float> r(3 * ns);
        for (float& v : r) v = float(rng.uniform() - 0.3);
        // The exact score: sum over channels of the weighted cosine of c_jc and r+_c.
        double rn[3] = {0, 0, 0};
        for (size_t e = 0; e < 3 * ns; ++e) rn[e % 3] += double(w3[e]) * std::max(0.0f, r[e]) * std::max(0.0f, r[e]);
        const ComplementShortlist list = pre.shortlist(r, 8, {});
        REQUIRE(list.top.size() == o.rerank + 1);
        for (const auto& [score, j] : list.top) {
            double exact = 0;
            for (size_t c = 0; c < 3; ++c) {
                double dot = 0;
                for (size_t i = 0; i < ns; ++i)
                    dot += double(w3[3 * i + c]) * m.column(j)[3 * i + c] * std::max(0.0f, r[3 * i + c]);
                if (sys.norm(j)[c] > 0) exact += dot / (sys.norm(j)[c] * std::sqrt(rn[c]));
            }
            CHECK(double(score) == doctest::Approx(exact).epsilon(2e-4));
            ++compared;
        }
    }
    CHECK(compared == 6 * (o.rerank + 1));
}
