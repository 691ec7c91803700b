// The complement prefilter's pruned selection (solver/prefilter_blocks.hpp) against its full scan:
// the same candidates and the same float scores, bit for bit, ties and exclusions included.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "solver/complement_search.hpp"
#include "solver/light_configuration.hpp"
#include "solver/prefilter_blocks.hpp"
#include "random/random.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;
using namespace ilp::solver;

namespace {

float prefilter_gaussian(ilp::random::Random& rng) {
    const double u = std::max(1e-12, rng.uniform()), v = rng.uniform();
    return float(std::sqrt(-2 * std::log(u)) * std::cos(6.283185307179586 * v));
}

// Bitwise: the pruned search must return the very floats the full scan computes.
bool same_selection(std::vector<ScoredCandidate> a, std::vector<ScoredCandidate> b) {
    std::sort(a.begin(), a.end(), ranks_before);
    std::sort(b.begin(), b.end(), ranks_before);
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].second != b[i].second || std::memcmp(&a[i].first, &b[i].first, sizeof(float)) != 0) return false;
    return true;
}

// Candidates of one kind: 0 gaussian; 1 tight clusters (the case blocks prune); 2 coordinates
// on a coarse grid (many exactly equal scores between different vectors); 3 clusters of exact
// duplicates (equal columns: ties broken by index only); 4 every vector the same; 5 gaussian with
// a decaying spectrum (the leading coordinates carry most of the energy, as along the complement
// search's principal axes: the members' early exit after their first coordinates then fires).
std::vector<float> prefilter_candidates(int kind, size_t n, size_t d, ilp::random::Random& rng) {
    std::vector<float> p(n * d);
    std::vector<float> centres(16 * d);
    for (float& c : centres) c = prefilter_gaussian(rng);
    for (size_t j = 0; j < n; ++j)
        for (size_t k = 0; k < d; ++k) {
            float& v = p[j * d + k];
            switch (kind) {
                case 0: v = prefilter_gaussian(rng); break;
                case 1: v = centres[(j % 16) * d + k] + 0.02f * prefilter_gaussian(rng); break;
                case 2: v = float(int(rng.below(5)) - 2) * 0.25f; break;
                case 3: v = centres[((j / 7) % 16) * d + k]; break;
                case 5: v = prefilter_gaussian(rng) * std::pow(0.9f, float(k)); break;
                default: v = centres[k]; break;
            }
        }
    return p;
}

}  // namespace

TEST_CASE("solver: the pruned prefilter selection equals the full scan, ties and exclusions included") {
    ilp::random::Random rng(2024);
    size_t cases = 0, scored = 0, offered = 0, exited = 0;
    for (size_t d : {size_t(128), size_t(20), size_t(5)})
        for (int kind = 0; kind < 6; ++kind) {
            const size_t n = d == 128 ? 1500 : 700;
            const std::vector<float> p = prefilter_candidates(kind, n, d, rng);
            const PrefilterBlocks blocks(p, d, kind == 2 ? 7 : 32);
            REQUIRE(blocks.candidates() == n);
            CHECK(blocks.blocks() >= n / 32);
            for (int t = 0; t < 8; ++t) {
                // Queries: random, a candidate itself (its cluster first), zero (every score 0),
                // on the grid of kind 2 (exact ties).
                std::vector<float> q(d);
                const uint32_t pick = uint32_t(rng.below(n));
                for (size_t k = 0; k < d; ++k)
                    q[k] = t % 4 == 0 ? prefilter_gaussian(rng) : t % 4 == 1 ? p[pick * d + k] : t % 4 == 2 ? 0.0f : float(int(rng.below(3)) - 1);
                // Exclusions: none; random sorted (with repeats and an index past the end); the
                // full scan's own best; all but a few (fewer left than wanted).
                std::vector<uint32_t> exclude;
                size_t want = std::vector<size_t>{1, 97, 33, 3000}[size_t(t) % 4];
                if (t % 3 == 1)
                    for (int e = 0; e < 40; ++e) exclude.push_back(uint32_t(rng.below(n + 3)));
                if (t % 3 == 2) {
                    size_t pool = 0;
                    for (const auto& c : blocks.top(q.data(), 20, {}, pool, false)) exclude.push_back(c.second);
                }
                if (t == 7)
                    for (uint32_t j = 5; j < n; ++j) exclude.push_back(j);
                std::sort(exclude.begin(), exclude.end());
                if (t % 3 == 1) exclude.push_back(exclude.back());  // a repeat
                size_t pool_full = 0, pool_pruned = 0;
                const size_t before = blocks.scored();
                const std::vector<ScoredCandidate> full = blocks.top(q.data(), want, exclude, pool_full, false, 2);
                const size_t mid = blocks.scored();
                const std::vector<ScoredCandidate> pruned = blocks.top(q.data(), want, exclude, pool_pruned, true);
                CHECK(mid - before == n);
                scored += blocks.scored() - mid;
                offered += n;
                CHECK(pool_full == pool_pruned);
                CHECK(full.size() == std::min(want, pool_full));
                CHECK(same_selection(full, pruned));
                for (const auto& c : pruned) CHECK(!std::binary_search(exclude.begin(), exclude.end(), c.second));
                // An unsorted exclusion list is outside the contract; the pruned call answers it
                // as the full scan does.
                std::vector<uint32_t> unsorted = {uint32_t(n - 1), 0, 3};
                size_t pa = 0, pb = 0;
                CHECK(same_selection(blocks.top(q.data(), want, unsorted, pa, false), blocks.top(q.data(), want, unsorted, pb, true)));
                CHECK(pa == pb);
                ++cases;
            }
            if (d == 128) exited += blocks.exited();
        }
    CHECK(cases == 144);
    MESSAGE("pruned selection scored " << scored << " of " << offered << " candidates, " << exited
                                       << " stopped after their first coordinates");
    CHECK(scored < offered);
    CHECK(exited > 0);  // the early exit ran, and the selections above stayed the full scan's
}

TEST_CASE("solver: pruning skips most of the blocks when the candidates cluster") {
    ilp::random::Random rng(77);
    const size_t n = 4000, d = 64;
    const std::vector<float> p = prefilter_candidates(1, n, d, rng);
    const PrefilterBlocks blocks(p, d);
    std::vector<float> q(p.begin() + 5 * std::ptrdiff_t(d), p.begin() + 6 * std::ptrdiff_t(d));  // candidate 5's cluster
    size_t pool = 0;
    const std::vector<ScoredCandidate> top = blocks.top(q.data(), 97, {}, pool, true);
    CHECK(pool == n);
    CHECK(top.size() == 97);
    // The 97 best are in candidate 5's cluster (250 vectors, 1/16 of all): few blocks past it.
    for (const auto& c : top) CHECK(c.second % 16 == 5);
    CHECK(blocks.scored() <= n / 4);
}

TEST_CASE("solver: the complement search answers the same with and without pruning") {
    test::TwoLightRooms f;
    LeastSquaresSystem sys(f.m, f.sensors, 2);
    ComplementSearchOptions on, off;
    on.prefilter_dims = off.prefilter_dims = 48;
    on.rerank = off.rerank = 24;
    off.prune = false;
    ComplementSearch pruned(sys, on), full(sys, off);
    ilp::random::Random rng(5);
    for (size_t t = 0; t < 12; ++t) {
        std::vector<uint32_t> rest;
        for (int k = 0; k < 3; ++k) rest.push_back(uint32_t(rng.below(f.cand.size())));
        std::sort(rest.begin(), rest.end());
        rest.erase(std::unique(rest.begin(), rest.end()), rest.end());
        const LightConfiguration c = fit_configuration(sys, rest);
        const std::vector<float> r = sys.residual(c.lights, c.a);
        const size_t want = t % 2 ? 8 : 40;
        CHECK(pruned.query(r, want, rest) == full.query(r, want, rest));
        const ComplementShortlist a = pruned.shortlist(r, want, rest), b = full.shortlist(r, want, rest);
        CHECK(a.pool == b.pool);
        CHECK(a.pool == f.cand.size() - rest.size());
        CHECK(same_selection(a.top, b.top));
        REQUIRE(!a.top.empty());
        for (uint32_t extra : {a.top.front().second, a.top.back().second, uint32_t(rng.below(f.cand.size()))})
            if (!std::binary_search(rest.begin(), rest.end(), extra)) CHECK(pruned.query(a, r, extra) == full.query(b, r, extra));
    }
    CHECK(full.prefilter_scored() == full.prefilter_offered());
    MESSAGE("two-room complements: pruned search scored " << pruned.prefilter_scored() << " of "
                                                         << pruned.prefilter_offered() << " candidates");
    CHECK(pruned.prefilter_scored() <= pruned.prefilter_offered());
}
