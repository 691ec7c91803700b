// Bounded least squares (0 <= x <= upper) against brute force over every assignment of the
// variables to {at 0, free, at upper}, and the cases with a known answer.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "solver/bounded_nnls.hpp"
#include "random/random.hpp"

using namespace ilp::solver;

namespace {

double bvls_objective(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& x) {
    return 0.5 * (A * x - y).squaredNorm();
}

// The minimum over the box by trying every split of the variables into lower / free / upper:
// the free ones solved by least squares with the others fixed, kept when feasible.
Eigen::VectorXd bvls_brute_force(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& u) {
    const int n = int(A.cols());
    Eigen::VectorXd best = Eigen::VectorXd::Zero(n);
    double best_f = bvls_objective(A, y, best);
    int total = 1;
    for (int j = 0; j < n; ++j) total *= 3;
    for (int code = 0; code < total; ++code) {
        std::vector<int> state(static_cast<size_t>(n), 0);
        int c = code;
        for (int j = 0; j < n; ++j) { state[size_t(j)] = c % 3; c /= 3; }
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        std::vector<int> free;
        for (int j = 0; j < n; ++j) {
            if (state[size_t(j)] == 2) x(j) = u(j);
            if (state[size_t(j)] == 1) free.push_back(j);
        }
        if (!free.empty()) {
            Eigen::MatrixXd Af(A.rows(), Eigen::Index(free.size()));
            for (size_t k = 0; k < free.size(); ++k) Af.col(Eigen::Index(k)) = A.col(free[k]);
            const Eigen::VectorXd r = y - A * x;
            const Eigen::VectorXd z = Af.colPivHouseholderQr().solve(r);
            bool ok = true;
            for (size_t k = 0; k < free.size(); ++k) {
                if (z(Eigen::Index(k)) < -1e-12 || z(Eigen::Index(k)) > u(free[k]) + 1e-12) ok = false;
                x(free[k]) = z(Eigen::Index(k));
            }
            if (!ok) continue;
        }
        const double f = bvls_objective(A, y, x);
        if (f < best_f) { best_f = f; best = x; }
    }
    return best;
}

Eigen::VectorXd bvls_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& u,
                           NnlsReport* report = nullptr) {
    const int n = int(A.cols());
    const Eigen::MatrixXd G = A.transpose() * A;
    const Eigen::VectorXd b = A.transpose() * y;
    std::vector<double> x(size_t(n), 0.0), upper(u.data(), u.data() + n);
    const NnlsReport r = bounded_nnls_gram(G.data(), b.data(), upper.data(), size_t(n), x.data(), 1e-12, y.norm());
    if (report) *report = r;
    return Eigen::Map<Eigen::VectorXd>(x.data(), n);
}

}  // namespace

TEST_CASE("bounded nnls: orthogonal columns clip each variable into its box") {
    // G = I: the unconstrained optimum is b; the answer is b clipped into [0, u].
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
    Eigen::VectorXd y(3), u(3);
    y << 2.0, -1.0, 0.5;
    u << 1.0, 1.0, 1.0;
    NnlsReport r;
    const Eigen::VectorXd x = bvls_solve(A, y, u, &r);
    CHECK(r.converged);
    CHECK(x(0) == doctest::Approx(1.0));
    CHECK(x(1) == doctest::Approx(0.0));
    CHECK(x(2) == doctest::Approx(0.5));
}

TEST_CASE("bounded nnls: an infinite bound is plain NNLS, and a bound hit makes the others compensate") {
    // Two overlapping columns: y = 3 c0 + 1 c1 exactly; with u0 = 2 the first saturates and the
    // second takes up what it can of the rest (the brute force says how much).
    Eigen::MatrixXd A(3, 2);
    A << 1, 0.5, 1, 1, 0, 1;
    Eigen::VectorXd y = A * Eigen::Vector2d(3, 1);
    Eigen::VectorXd inf(2);
    inf << std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity();
    Eigen::VectorXd x = bvls_solve(A, y, inf);
    CHECK(x(0) == doctest::Approx(3.0));
    CHECK(x(1) == doctest::Approx(1.0));
    Eigen::VectorXd u(2);
    u << 2.0, 10.0;
    x = bvls_solve(A, y, u);
    const Eigen::VectorXd ref = bvls_brute_force(A, y, u);
    CHECK(x(0) == doctest::Approx(2.0));
    CHECK(x(1) > 1.0);  // compensates for the clipped first light
    CHECK(x(1) == doctest::Approx(ref(1)).epsilon(1e-9));
}

TEST_CASE("bounded nnls: random problems match brute force over every active set") {
    ilp::random::Random rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const int m = 8, n = 1 + trial % 6;
        Eigen::MatrixXd A(m, n);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < n; ++j) A(i, j) = rng.uniform();
        Eigen::VectorXd y(m), u(n);
        for (int i = 0; i < m; ++i) y(i) = 3.0 * rng.uniform() - 0.5;
        for (int j = 0; j < n; ++j) u(j) = trial % 3 == 0 ? std::numeric_limits<double>::infinity() : 2.0 * rng.uniform();
        NnlsReport r;
        const Eigen::VectorXd x = bvls_solve(A, y, u, &r);
        const Eigen::VectorXd ref = bvls_brute_force(A, y, u.cwiseMin(1e6));
        CAPTURE(trial);
        CHECK(r.converged);
        for (int j = 0; j < n; ++j) {
            CHECK(x(j) >= 0.0);
            CHECK(x(j) <= u(j));
        }
        CHECK(bvls_objective(A, y, x) == doctest::Approx(bvls_objective(A, y, ref)).epsilon(1e-9));
    }
}
