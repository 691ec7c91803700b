// The inner-product kernels that skip work (a weighted copy, the zero pattern of a column) give
// dot3d's values bit for bit, so a faster Gram row leaves every design unchanged.
#include <doctest/doctest.h>

#include <cstring>
#include <vector>

#include "solver/kernels.hpp"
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
