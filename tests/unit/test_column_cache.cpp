// The refinement's column cache (ColumnCache): a kept column is returned bit for bit, memory is
// bounded by its two generations, and a refinement that uses it makes exactly the moves of one that
// asks the estimator every time, with fewer estimator calls.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "solver/column_cache.hpp"
#include "solver/refine.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;
using namespace ilp::solver;

namespace {

std::vector<float> cached_column_for(float seed, size_t n) {
    std::vector<float> c(n);
    for (size_t e = 0; e < n; ++e) c[e] = std::sin(seed * 17.0f + float(e)) * 1e-3f;
    return c;
}

bool cache_same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("column cache: exact positions, bit-identical columns, two bounded generations") {
    const size_t n = 30;
    // Room for 3 columns per generation.
    ColumnCache cache(n, 2 * 3 * n * sizeof(float));
    std::vector<float> out(n);
    for (int i = 0; i < 3; ++i) {
        const std::vector<float> c = cached_column_for(float(i), n);
        CHECK_FALSE(cache.find({float(i), 1.0f, 2.0f}, out.data()));
        cache.insert({float(i), 1.0f, 2.0f}, c.data());
    }
    // The third insert filled the first generation: all three are now the previous one.
    for (int i = 0; i < 3; ++i) {
        const std::vector<float> c = cached_column_for(float(i), n);
        REQUIRE(cache.find({float(i), 1.0f, 2.0f}, out.data()));
        CHECK(std::memcmp(out.data(), c.data(), n * sizeof(float)) == 0);
    }
    // Found again, they moved back into the current generation (which then rotated once more).
    // A position one ulp away, or -0 for +0, is another position.
    CHECK_FALSE(cache.find({std::nextafter(1.0f, 2.0f), 1.0f, 2.0f}, out.data()));
    CHECK_FALSE(cache.find({-0.0f, 1.0f, 2.0f}, out.data()));
    // Six new columns push the old ones out: at most two generations are kept.
    for (int i = 10; i < 16; ++i) cache.insert({float(i), 0.0f, 0.0f}, cached_column_for(float(i), n).data());
    for (int i = 0; i < 3; ++i) CHECK_FALSE(cache.find({float(i), 1.0f, 2.0f}, out.data()));
    for (int i = 13; i < 16; ++i) CHECK(cache.find({float(i), 0.0f, 0.0f}, out.data()));
    CHECK(cache.hits() == 6);
}

TEST_CASE("column cache: a refinement with it gives the same design bit for bit with fewer estimator calls") {
    test::FourLightRooms f;
    LeastSquaresSystem sys(f.m, f.sensors, 1);
    const ColumnSource source(f.est, f.sensors);
    const std::vector<std::vector<uint32_t>> starts = {{5, 40, 90, 130}};
    for (const auto& raw : starts) {
        std::vector<uint32_t> start;
        for (uint32_t j : raw) start.push_back(j % uint32_t(f.cand.size()));
        const LightConfiguration c = fit_configuration(sys, start);
        ColumnCache cache(sys.n3());
        RefineOptions with, without;
        with.columns = &cache;
        // Twice with the same cache: the second run finds most of its columns kept.
        const RefineResult a = refine_positions(sys, f.set, source, c, with);
        const RefineResult a2 = refine_positions(sys, f.set, source, c, with);
        const RefineResult b = refine_positions(sys, f.set, source, c, without);
        for (const RefineResult* r : {&a, &a2}) {
            CHECK(cache_same_bits(r->error, b.error));
            CHECK(r->estimator_calls == b.estimator_calls);
            REQUIRE(r->lights.size() == b.lights.size());
            for (size_t i = 0; i < b.lights.size(); ++i) {
                CHECK(r->lights[i].position == b.lights[i].position);
                for (int ch = 0; ch < 3; ++ch) CHECK(cache_same_bits(r->flux[i][size_t(ch)], b.flux[i][size_t(ch)]));
            }
        }
        MESSAGE(start.size() << " lights: " << cache.misses() << " estimator calls for " << 2 * b.estimator_calls
                             << " columns asked (" << cache.hits() << " kept)");
        CHECK(cache.hits() + cache.misses() == 2 * b.estimator_calls);
        CHECK(cache.misses() <= b.estimator_calls);  // the second run traced nothing new
        CHECK(cache.hits() >= b.estimator_calls);
    }
}
