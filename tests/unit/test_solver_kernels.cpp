// The inner-product kernels that skip work (a weighted copy, the zero pattern of a column) give
// dot3d's values bit for bit, so a faster Gram row leaves every design unchanged.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "solver/kernels.hpp"
#include "solver/least_squares_system.hpp"
#include "random/random.hpp"

using namespace ilp::solver;

namespace {

bool same_bits(const double a[3], const double b[3]) { return std::memcmp(a, b, 3 * sizeof(double)) == 0; }

}  // namespace

TEST_CASE("solver kernels: dot3w and dot3s equal dot3d bit for bit, zero sensors and odd counts included") {
    ilp::random::Random rng(23);
    size_t sparse_cases = 0;
    for (size_t sensors : {1u, 2u, 7u, 8u, 9u, 250u, 501u}) {
        const size_t n3 = 3 * sensors;
        for (int trial = 0; trial < 20; ++trial) {
            std::vector<float> a(n3), b(n3), w(n3);
            for (size_t i = 0; i < sensors; ++i) {
                // About half the sensors unlit in every channel (as behind a wall), some in one.
                const bool dark = rng.uniform() < 0.5;
                const float wi = float(0.1 + rng.uniform());
                for (size_t c = 0; c < 3; ++c) {
                    a[3 * i + c] = dark || rng.uniform() < 0.1 ? 0.0f : float(rng.uniform() * 1e-3);
                    b[3 * i + c] = float(rng.uniform() * 3e-3);
                    w[3 * i + c] = wi;
                }
            }
            double want[3], got_w[3], got_s[3];
            dot3d(a.data(), b.data(), w.data(), n3, want);
            std::vector<double> aw(n3);
            weighted_copy(a.data(), w.data(), n3, aw.data());
            dot3w(aw.data(), b.data(), n3, got_w);
            NonzeroSensors nz;
            nz.assign(a.data(), n3);
            dot3s(aw.data(), nz, b.data(), got_s);
            CHECK(same_bits(want, got_w));
            CHECK(same_bits(want, got_s));
            // ... and from the copy weighted at the nonzero sensors only (the refinement's): the
            // entries left out are never read (NaN there would show).
            std::vector<double> aw_at(n3, std::nan(""));
            weighted_copy_at(a.data(), w.data(), nz, aw_at.data());
            double got_at[3];
            dot3s(aw_at.data(), nz, b.data(), got_at);
            CHECK(same_bits(want, got_at));
            CHECK(nz.even.size() + nz.odd.size() + nz.tail.size() < sensors + 1);
            sparse_cases += nz.even.size() + nz.odd.size() + nz.tail.size() < sensors;
            // a against itself (a light's Gram diagonal) too.
            dot3d(a.data(), a.data(), w.data(), n3, want);
            dot3s(aw.data(), nz, a.data(), got_s);
            CHECK(same_bits(want, got_s));
        }
    }
    CHECK(sparse_cases > 100);  // most cases did skip sensors
}

namespace {

// A column whose sensors come in 8-sensor blocks that are wholly unlit with probability
// `dark_blocks` (a wall between them and the light), the others lit here and there, with -0 among
// the zeros.
std::vector<float> blocky_column(ilp::random::Random& rng, size_t sensors, double dark_blocks) {
    std::vector<float> a(3 * sensors, 0.0f);
    bool dark = false;
    for (size_t i = 0; i < sensors; ++i) {
        if (i % 8 == 0) dark = rng.uniform() < dark_blocks;
        for (size_t c = 0; c < 3; ++c)
            a[3 * i + c] = dark ? (rng.uniform() < 0.3 ? -0.0f : 0.0f)
                                : rng.uniform() < 0.2 ? 0.0f : float(rng.uniform() * 1e-3);
    }
    return a;
}

}  // namespace

TEST_CASE("solver kernels: dot3f and dot3d over a column's nonzero blocks (in place or packed) equal the dense sums bit for bit") {
    ilp::random::Random rng(29);
    size_t skipped = 0, cases = 0;
    for (size_t sensors : {1u, 7u, 8u, 9u, 16u, 17u, 250u, 501u}) {
        const size_t n3 = 3 * sensors;
        for (double dark : {0.0, 0.5, 0.9, 1.0}) {
            for (size_t gap : {0u, 1u, 3u}) {
                std::vector<float> a = blocky_column(rng, sensors, dark), b(n3);
                for (float& v : b) v = float((rng.uniform() - 0.4) * 3e-3);  // residuals have both signs
                std::vector<BlockRun> runs;
                append_block_runs(a.data(), n3, gap, runs);
                std::vector<float> packed;
                size_t read = 0;
                for (const BlockRun& r : runs) {
                    CHECK(r.begin < r.end);
                    CHECK(r.end <= n3 / 24);
                    read += r.end - r.begin;
                    packed.insert(packed.end(), a.begin() + std::ptrdiff_t(24 * r.begin), a.begin() + std::ptrdiff_t(24 * r.end));
                }
                // Every block outside the runs is zero.
                for (size_t blk = 0, r = 0; blk < n3 / 24; ++blk) {
                    while (r < runs.size() && runs[r].end <= blk) ++r;
                    if (r < runs.size() && runs[r].begin <= blk) continue;
                    for (size_t e = 24 * blk; e < 24 * blk + 24; ++e) CHECK(a[e] == 0.0f);
                }
                double want[3], in_place[3], from_packed[3];
                dot3f(a.data(), b.data(), n3, want);
                dot3f_runs(a.data(), b.data(), n3, runs.data(), runs.size(), in_place);
                // The packed stream: the runs' blocks, then the tail past the last whole block.
                packed.insert(packed.end(), a.begin() + std::ptrdiff_t(n3 / 24 * 24), a.end());
                dot3f_packed(packed.data(), b.data(), n3, runs.data(), runs.size(), from_packed);
                CHECK(same_bits(want, in_place));
                CHECK(same_bits(want, from_packed));
                // dot3d over the same runs: A^T W y and the squared column norms.
                std::vector<float> w(n3);
                for (size_t i = 0; i < sensors; ++i) w[3 * i] = w[3 * i + 1] = w[3 * i + 2] = float(0.1 + rng.uniform());
                double by[3], by_runs[3], cc[3], cc_runs[3];
                dot3d(a.data(), b.data(), w.data(), n3, by);
                dot3d_runs(a.data(), b.data(), w.data(), n3, runs.data(), runs.size(), by_runs);
                dot3d(a.data(), a.data(), w.data(), n3, cc);
                dot3d_runs(a.data(), a.data(), w.data(), n3, runs.data(), runs.size(), cc_runs);
                CHECK(same_bits(by, by_runs));
                CHECK(same_bits(cc, cc_runs));
                skipped += read < n3 / 24;
                ++cases;
            }
        }
    }
    CHECK(skipped > cases / 3);  // many cases did skip blocks
}

TEST_CASE("least-squares system: project_all and subtract_column equal the dense passes, packed (sparse matrix) or in place (dense)") {
    ilp::random::Random rng(31);
    const size_t ns = 203, nl = 60;
    for (double dark : {0.8, 0.1}) {  // 0.8: the nonzero blocks are packed; 0.1: read in place
        ilp::ContributionMatrix m(nl, ns);
        for (size_t j = 0; j < nl; ++j) {
            const std::vector<float> col = blocky_column(rng, ns, dark);
            std::copy(col.begin(), col.end(), m.column(j));
        }
        ilp::SensorSet sensors(ns);
        for (auto& s : sensors) s.target = {float(rng.uniform()), float(rng.uniform()), float(rng.uniform())};
        ilp::solver::LeastSquaresSystem sys(m, sensors, 2);
        const double share = double(sys.blocks_read()) / double(sys.blocks_dense());
        CHECK(share < 1.0);
        CHECK((dark > 0.5 ? share < 0.5 : share > 0.7));
        std::vector<float> v(3 * ns), got;
        for (float& x : v) x = float(rng.uniform() - 0.5);
        sys.project_all(v.data(), got);
        REQUIRE(got.size() == 3 * nl);
        for (size_t j = 0; j < nl; ++j) {
            double want[3], one[3];
            dot3f(m.column(j), v.data(), 3 * ns, want);
            sys.dot3f_column(j, v.data(), one);
            CHECK(same_bits(want, one));
            for (size_t c = 0; c < 3; ++c) {
                const float w = float(want[c]);
                CHECK(std::memcmp(&got[3 * j + c], &w, sizeof(float)) == 0);
            }
        }
        // With a skip mask: the flagged entries stay as they were, the others as without it.
        std::vector<char> skip(nl, 0);
        for (size_t j = 0; j < nl; j += 3) skip[j] = 1;
        std::vector<float> masked(3 * nl, -7.0f);
        sys.project_all(v.data(), masked, &skip);
        for (size_t e = 0; e < 3 * nl; ++e)
            CHECK((skip[e / 3] ? masked[e] == -7.0f : std::memcmp(&masked[e], &got[e], sizeof(float)) == 0));
        // subtract_column over the same runs: the residual of a design (some factors 0) equals
        // the loop over every entry, bit for bit.
        std::vector<double> dense(sys.target().begin(), sys.target().end()), runs = dense;
        for (size_t j = 0; j < nl; ++j) {
            const double x[3] = {j % 5 == 0 ? 0.0 : rng.uniform(), rng.uniform() * 3, j % 7 == 0 ? 0.0 : rng.uniform()};
            const float* col = m.column(j);
            for (size_t e = 0; e < 3 * ns; e += 3) {
                dense[e] -= x[0] * col[e];
                dense[e + 1] -= x[1] * col[e + 1];
                dense[e + 2] -= x[2] * col[e + 2];
            }
            sys.subtract_column(j, x, runs.data());
        }
        CHECK(std::memcmp(dense.data(), runs.data(), dense.size() * sizeof(double)) == 0);
    }
}
