// The refinement's fit of placed lights (solver/refine: fit_placed) against normal equations
// built here from the columns, dense, in plain double loops: lights in opposite rooms of the
// two-room scene share no sensor, so the refinement skips their Gram entries by sensor-block
// masks; the fit must not change for it.
#include <doctest/doctest.h>

#include <cmath>

#include "ilp/column_source.hpp"
#include "solver/nnls.hpp"
#include "solver/refine.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp;
using namespace ilp::solver;

TEST_CASE("refine: the fit of lights that share no sensor equals the dense normal equations") {
    test::FourLightRooms f;
    LeastSquaresSystem sys(f.m, f.sensors, 1);
    const ColumnSource source(f.est, f.sensors);
    const size_t n3 = sys.n3();
    // Two lights on each side of the wall, hugging it at either end, far from the door (z in
    // [2, 3]): a ray from one of them to the other room's floor meets the wall within 1.1 m of
    // the light's own z, so it never passes the door. One more by the door overlaps both rooms.
    const std::vector<Vec3> at = {{-0.05f, 2.5f, 0.3f}, {-0.05f, 2.5f, 5.7f}, {0.05f, 2.5f, 0.3f},
                                  {0.05f, 2.5f, 5.7f}, {0.6f, 2.0f, 2.5f}};
    PlacedLights lights;
    for (Vec3 p : at) {
        std::vector<float> col(n3);
        source.columns(&p, 1, col.data());
        lights.add(p, -1, std::move(col));
    }
    // The premise: some pairs share no sensor (left corner lights and right corner lights).
    auto shared = [&](size_t p, size_t q) {
        size_t n = 0;
        for (size_t e = 0; e < n3; ++e) n += lights.column[p][e] > 0 && lights.column[q][e] > 0;
        return n;
    };
    CHECK(shared(0, 2) == 0);
    CHECK(shared(0, 3) == 0);
    CHECK(shared(1, 2) == 0);
    CHECK(shared(1, 3) == 0);
    CHECK(shared(0, 4) > 0);
    CHECK(shared(2, 4) > 0);

    std::vector<Rgb3> a;
    const double error = fit_placed(sys, lights, a);

    const size_t k = lights.size();
    const std::vector<float>& w = sys.weights3();
    const std::vector<float>& y = sys.target();
    Rgb3 sq{};
    for (int c = 0; c < 3; ++c) {
        std::vector<double> G(k * k), b(k), x(k, 0.0);
        for (size_t p = 0; p < k; ++p) {
            for (size_t q = 0; q < k; ++q) {
                double s = 0;
                for (size_t e = size_t(c); e < n3; e += 3)
                    s += double(w[e]) * double(lights.column[p][e]) * double(lights.column[q][e]);
                G[q * k + p] = s;
            }
            double s = 0;
            for (size_t e = size_t(c); e < n3; e += 3) s += double(w[e]) * double(lights.column[p][e]) * double(y[e]);
            b[p] = s;
        }
        nnls_gram(G.data(), b.data(), k, x.data(), 1e-12, std::sqrt(sys.yy()[size_t(c)]));
        double e2 = sys.yy()[size_t(c)];
        for (size_t p = 0; p < k; ++p) {
            double gx = 0;
            for (size_t q = 0; q < k; ++q) gx += G[q * k + p] * x[q];
            e2 += x[p] * (gx - 2 * b[p]);
            CHECK(a[p][size_t(c)] == doctest::Approx(x[p]).epsilon(1e-9).scale(1e-12));
        }
        sq[size_t(c)] = std::max(0.0, e2);
    }
    CHECK(error == doctest::Approx(sys.relative_error(sq)).epsilon(1e-9));
    MESSAGE(k << " lights, fit error " << error << " %");
}
