// NNLS against brute force (every active set enumerated), KKT conditions, and recovery of
// known sparse solutions, for both the Gram-form and the all-candidates solver.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "ilp/contribution.hpp"
#include "ilp/sensor.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/nnls.hpp"
#include "random/random.hpp"

#include <Eigen/Dense>

using namespace ilp;
using namespace ilp::solver;

namespace {

double objective(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& x) {
    return 0.5 * (A * x - y).squaredNorm();
}

// Minimum of 1/2|Ax - y|^2 over x >= 0 by trying every support.
Eigen::VectorXd brute_force(const Eigen::MatrixXd& A, const Eigen::VectorXd& y) {
    const int n = int(A.cols());
    Eigen::VectorXd best = Eigen::VectorXd::Zero(n);
    double best_f = objective(A, y, best);
    for (int mask = 1; mask < (1 << n); ++mask) {
        std::vector<int> s;
        for (int j = 0; j < n; ++j)
            if (mask >> j & 1) s.push_back(j);
        Eigen::MatrixXd As(A.rows(), s.size());
        for (size_t k = 0; k < s.size(); ++k) As.col(k) = A.col(s[k]);
        Eigen::VectorXd z = As.colPivHouseholderQr().solve(y);
        if (z.minCoeff() < 0) continue;
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        for (size_t k = 0; k < s.size(); ++k) x[s[k]] = z[k];
        double f = objective(A, y, x);
        if (f < best_f) {
            best_f = f;
            best = x;
        }
    }
    return best;
}

Eigen::MatrixXd random_matrix(ilp::random::Random& rng, int rows, int cols, bool nonneg) {
    Eigen::MatrixXd A(rows, cols);
    for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) A(i, j) = nonneg ? rng.uniform() : rng.uniform() * 2 - 1;
    return A;
}

}  // namespace

TEST_CASE("nnls: Gram form matches brute force over every active set") {
    ilp::random::Random rng(7);
    for (int trial = 0; trial < 60; ++trial) {
        const int n = 2 + int(rng.below(7)), m = 3 + int(rng.below(12));
        Eigen::MatrixXd A = random_matrix(rng, m, n, trial % 2 == 0);
        Eigen::VectorXd y(m);
        for (int i = 0; i < m; ++i) y[i] = rng.uniform() * 2 - (trial % 3 == 0 ? 1.5 : 0.5);
        Eigen::MatrixXd G = A.transpose() * A;
        Eigen::VectorXd b = A.transpose() * y;
        std::vector<double> x(n, 0.0);
        if (trial % 4 == 1)  // warm start from an arbitrary (partly infeasible) point
            for (int j = 0; j < n; ++j) x[j] = rng.uniform() - 0.3;
        NnlsReport rep = nnls_gram(G.data(), b.data(), n, x.data(), 1e-12, y.norm());
        CHECK(rep.converged);
        Eigen::VectorXd xe = Eigen::Map<Eigen::VectorXd>(x.data(), n);
        Eigen::VectorXd ref = brute_force(A, y);
        CHECK(objective(A, y, xe) <= objective(A, y, ref) + 1e-10 * (1 + y.squaredNorm()));
        // KKT: x >= 0, gradient w = A^T(y - Ax) <= 0 where x = 0 and = 0 where x > 0.
        Eigen::VectorXd w = b - G * xe;
        for (int j = 0; j < n; ++j) {
            CHECK(x[j] >= 0);
            if (x[j] > 0) CHECK(std::fabs(w[j]) <= 1e-8 * (1 + y.norm()) * (1 + A.col(j).norm()));
            else CHECK(w[j] <= 1e-8 * (1 + y.norm()) * (1 + A.col(j).norm()));
        }
    }
}

TEST_CASE("nnls: all-candidates solver recovers a sparse non-negative solution exactly") {
    // 200 sensors, 150 candidates that each reach a random 15% of the sensors (occlusion), target
    // made by 5 of them with RGB factors. With more sensors than candidates the non-negative
    // solution is unique, so it must be found exactly, through several working-set passes.
    ilp::random::Random rng(11);
    const size_t ns = 200, nl = 150;
    ContributionMatrix m(nl, ns);
    for (size_t j = 0; j < nl; ++j)
        for (size_t i = 0; i < ns; ++i) {
            float v = rng.uniform() < 0.15 ? float(0.2 + rng.uniform()) : 0.0f;
            for (int c = 0; c < 3; ++c) m.column(j)[3 * i + c] = v;
        }
    SensorSet sensors(ns);
    const uint32_t truth[5] = {3, 37, 80, 111, 149};
    const double flux[5][3] = {{1, 2, 3}, {4, 0.5, 1}, {2, 2, 2}, {0.3, 1, 0.1}, {5, 1, 0}};
    for (size_t i = 0; i < ns; ++i) {
        for (int c = 0; c < 3; ++c) {
            double v = 0;
            for (int k = 0; k < 5; ++k) v += flux[k][c] * m.at(truth[k], i, c);
            sensors[i].target[c] = float(v);
        }
    }
    LeastSquaresSystem sys(m, sensors, 2);
    NnlsReport rep;
    SparseSolution s = nnls_all(sys, {}, &rep);
    CHECK(rep.converged);
    // Channel 2 of light 5 is zero, so at most 5 indices, and each must be a true light.
    // The float32 matrix leaves rounding-level (1e-8) factors on other candidates; beyond those,
    // exactly the true lights with their factors.
    std::vector<size_t> big;
    for (size_t k = 0; k < s.index.size(); ++k)
        if (std::max({s.a[k][0], s.a[k][1], s.a[k][2]}) > 1e-5) big.push_back(k);
    REQUIRE(big.size() == 5);
    for (size_t k = 0; k < 5; ++k) {
        CHECK(s.index[big[k]] == truth[k]);
        for (int c = 0; c < 3; ++c) CHECK(s.a[big[k]][c] == doctest::Approx(flux[k][c]).epsilon(1e-4));
    }
    CHECK(sys.relative_error(sys.squared_error(s.index, s.a)) < 0.01);
}

TEST_CASE("nnls: all-candidates solver satisfies KKT on an unreachable target, any thread count") {
    ilp::random::Random rng(5);
    const size_t ns = 80, nl = 900;
    ContributionMatrix m(nl, ns);
    for (size_t j = 0; j < nl; ++j) {
        // Smooth "lights": a bump centred somewhere along a line of sensors.
        double centre = rng.uniform() * ns, width = 3 + rng.uniform() * 20;
        for (size_t i = 0; i < ns; ++i) {
            double v = 1.0 / (1.0 + (double(i) - centre) * (double(i) - centre) / (width * width));
            for (int c = 0; c < 3; ++c) m.column(j)[3 * i + c] = float(v * (0.5 + 0.25 * c));
        }
    }
    SensorSet sensors(ns);
    for (size_t i = 0; i < ns; ++i) {
        sensors[i].target = Rgb(i % 10 < 5 ? 1.0f : 0.2f, 0.5f, i < ns / 2 ? 1.0f : 0.0f);
        sensors[i].weight = 1.0f + float(i % 3);
    }
    LeastSquaresSystem sys1(m, sensors, 1), sys2(m, sensors, 2);
    NnlsReport rep;
    SparseSolution s1 = nnls_all(sys1, {}, &rep), s2 = nnls_all(sys2, {});
    CHECK(rep.converged);
    REQUIRE(s1.index == s2.index);
    for (size_t k = 0; k < s1.a.size(); ++k) CHECK(s1.a[k] == s2.a[k]);

    // KKT in double precision, straight from the matrix: gradient <= 0 everywhere, ~0 on support.
    std::vector<double> r(3 * ns);
    for (size_t i = 0; i < ns; ++i)
        for (int c = 0; c < 3; ++c) r[3 * i + c] = sensors[i].target[c];
    for (size_t k = 0; k < s1.index.size(); ++k)
        for (size_t e = 0; e < 3 * ns; ++e) r[e] -= s1.a[k][e % 3] * m.column(s1.index[k])[e];
    double worst = 0;
    for (size_t j = 0; j < nl; ++j) {
        for (int c = 0; c < 3; ++c) {
            double g = 0, nj = 0, ny = 0;
            for (size_t i = 0; i < ns; ++i) {
                g += sensors[i].weight * m.at(j, i, c) * r[3 * i + c];
                nj += sensors[i].weight * double(m.at(j, i, c)) * m.at(j, i, c);
                ny += sensors[i].weight * double(sensors[i].target[c]) * sensors[i].target[c];
            }
            if (ny == 0) continue;
            double cosine = g / std::sqrt(nj * ny);
            auto it = std::find(s1.index.begin(), s1.index.end(), uint32_t(j));
            bool on_support = it != s1.index.end() && s1.a[size_t(it - s1.index.begin())][c] > 0;
            worst = std::max(worst, on_support ? std::fabs(cosine) : cosine);
        }
    }
    CHECK(worst < 1e-4);
    for (auto& a : s1.a)
        for (double v : a) CHECK(v >= 0);
}

namespace {

bool bits_equal(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Appends variable j of the Gram problem (G, b) to s.
void append_gram_column(IncrementalNnls& s, const Eigen::MatrixXd& G, const Eigen::VectorXd& b, const std::vector<int>& vars,
                   int j) {
    std::vector<double> row;
    for (int v : vars) row.push_back(G(j, v));
    s.append(row.data(), G(j, j), b[j]);
}

}  // namespace

TEST_CASE("nnls: an incremental problem stays at the optimum through appends and removals") {
    // The factor's cached forward substitution must never outlive the rows it was computed from:
    // after every change the solution is checked against a fresh solve of the same variables.
    ilp::random::Random rng(11);
    for (int trial = 0; trial < 12; ++trial) {
        const int n = 10 + int(rng.below(8)), m = 20 + int(rng.below(10));
        Eigen::MatrixXd A = random_matrix(rng, m, n, trial % 2 == 0);
        Eigen::VectorXd y(m);
        for (int i = 0; i < m; ++i) y[i] = rng.uniform() * 2 - 0.5;
        const Eigen::MatrixXd G = A.transpose() * A;
        // Every other trial gives every variable the same right-hand side, so that after a
        // removal the rows that moved up keep their right-hand sides (only the factor's own
        // bookkeeping can then tell that their forward values are stale).
        const Eigen::VectorXd b = trial % 2 == 0 ? Eigen::VectorXd(A.transpose() * y) : Eigen::VectorXd::Constant(n, 0.25 * y.norm());
        IncrementalNnls s(1e-12, y.norm(), 4);
        std::vector<int> vars;
        for (int step = 0; step < 40; ++step) {
            const bool add = vars.size() < 3 || (vars.size() < size_t(n) && rng.below(3) != 0);
            if (add) {
                int j;
                do j = int(rng.below(uint64_t(n))); while (std::find(vars.begin(), vars.end(), j) != vars.end());
                append_gram_column(s, G, b, vars, j);
                vars.push_back(j);
            } else {
                const size_t i = rng.below(vars.size());
                s.remove(i);
                vars[i] = vars.back();
                vars.pop_back();
            }
            REQUIRE(s.solve().converged);
            // The same variables solved from scratch.
            const size_t k = vars.size();
            std::vector<double> Gs(k * k), bs(k), x(k, 0.0);
            for (size_t p = 0; p < k; ++p) {
                bs[p] = b[vars[p]];
                for (size_t q = 0; q < k; ++q) Gs[q * k + p] = G(vars[p], vars[q]);
            }
            nnls_gram(Gs.data(), bs.data(), k, x.data(), 1e-12, y.norm());
            double fresh = y.squaredNorm();
            for (size_t p = 0; p < k; ++p) {
                double gx = 0;
                for (size_t q = 0; q < k; ++q) gx += Gs[q * k + p] * x[q];
                fresh += x[p] * (gx - 2 * bs[p]);
            }
            CHECK(std::fabs(s.squared_error(y.squaredNorm()) - std::max(0.0, fresh)) <= 1e-9 * y.squaredNorm());
            for (size_t p = 0; p < k; ++p) CHECK(s.x(p) >= 0);
        }
    }
}

TEST_CASE("nnls: a scratch copy (copy_from) solves exactly as the copied problem does") {
    // The screened refinement copies the other lights' factored problem into one scratch object
    // per trial point; the copy must behave as a fresh copy bit for bit, whatever the scratch
    // held before (a larger problem, another one solved in it).
    ilp::random::Random rng(23);
    for (int trial = 0; trial < 10; ++trial) {
        const int n = 8 + int(rng.below(10)), m = 30;
        Eigen::MatrixXd A = random_matrix(rng, m, n + 1, true);
        Eigen::VectorXd y(m);
        for (int i = 0; i < m; ++i) y[i] = rng.uniform() * 2 - 0.3;
        const Eigen::MatrixXd G = A.transpose() * A;
        const Eigen::VectorXd b = A.transpose() * y;
        IncrementalNnls base(1e-10, y.norm(), size_t(n + 1));
        std::vector<int> vars;
        for (int j = 0; j < n; ++j) {
            append_gram_column(base, G, b, vars, j);
            vars.push_back(j);
        }
        base.solve();
        IncrementalNnls scratch = base;
        for (int round = 0; round < 3; ++round) {
            // Dirty the scratch: the full problem, a removal, a solve.
            scratch.copy_from(base);
            append_gram_column(scratch, G, b, vars, n);
            scratch.remove(rng.below(size_t(n)));
            scratch.solve();
            // Now the same trial on a fresh copy and on the scratch.
            IncrementalNnls fresh = base;
            scratch.copy_from(base);
            append_gram_column(fresh, G, b, vars, n);
            append_gram_column(scratch, G, b, vars, n);
            const NnlsReport rf = fresh.solve();
            const NnlsReport rs = scratch.solve();
            CHECK(rf.iterations == rs.iterations);
            CHECK(rf.converged == rs.converged);
            REQUIRE(fresh.size() == scratch.size());
            for (size_t p = 0; p < fresh.size(); ++p) CHECK(bits_equal(fresh.x(p), scratch.x(p)));
            CHECK(bits_equal(fresh.squared_error(y.squaredNorm()), scratch.squared_error(y.squaredNorm())));
        }
    }
}
