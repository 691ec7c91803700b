// NnlsFromZero (a Lawson-Hanson path recorded without one variable, resumed where that variable
// would first enter) against plain nnls_gram from zero: the same x and report bit for bit, on
// random problems with ties, zero columns, dependent columns, and the variable entering first,
// late or never.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "random/random.hpp"
#include "solver/nnls.hpp"

using namespace ilp::solver;

namespace {

using Column = std::vector<double>;

// G = A^T A (column-major, G[q * n + p]) and b = A^T y, summed in a fixed order.
void gram(const std::vector<Column>& a, const Column& y, std::vector<double>& G, std::vector<double>& b) {
    const size_t n = a.size();
    G.assign(n * n, 0.0);
    b.assign(n, 0.0);
    for (size_t p = 0; p < n; ++p) {
        for (size_t q = 0; q < n; ++q) {
            double s = 0;
            for (size_t i = 0; i < y.size(); ++i) s += a[p][i] * a[q][i];
            G[q * n + p] = s;
        }
        double s = 0;
        for (size_t i = 0; i < y.size(); ++i) s += a[p][i] * y[i];
        b[p] = s;
    }
}

}  // namespace

TEST_CASE("nnls: NnlsFromZero reproduces nnls_gram from zero bit for bit") {
    ilp::random::Random rng(20);
    size_t first = 0, late = 0, never = 0, compared = 0, ties = 0;
    for (int problem = 0; problem < 160; ++problem) {
        const size_t n = 2 + size_t(rng.uniform() * (problem % 4 == 0 ? 28 : 11));
        const size_t rows = 3 + size_t(rng.uniform() * 2.0 * double(n));
        std::vector<Column> a(n, Column(rows));
        for (size_t j = 0; j < n; ++j) {
            const double kind = rng.uniform();
            for (size_t i = 0; i < rows; ++i) a[j][i] = rng.uniform() < 0.3 ? 0.0 : rng.uniform();
            if (j > 0 && kind < 0.1) a[j] = a[j - 1];  // an exact copy: equal scores
            else if (j > 0 && kind < 0.2)
                for (size_t i = 0; i < rows; ++i) a[j][i] = 2 * a[j - 1][i];  // brighter copy: a tie, larger G_jj
            else if (j > 1 && kind < 0.27)
                for (size_t i = 0; i < rows; ++i) a[j][i] = a[j - 1][i] + a[j - 2][i];  // dependent
            else if (kind < 0.32)
                for (size_t i = 0; i < rows; ++i) a[j][i] = 0;  // dark
        }
        Column y(rows);
        for (size_t i = 0; i < rows; ++i) y[i] = rng.uniform() * 1.5 - 0.5;
        const size_t l = size_t(rng.uniform() * double(n));
        const double scale = std::sqrt([&] {
            double s = 0;
            for (double v : y) s += v * v;
            return s;
        }());
        const double tolerance = problem % 3 == 0 ? 1e-10 : 1e-5;

        // Recorded with l's row, column and right-hand side unusable: they must not be read.
        std::vector<double> G, b;
        gram(a, y, G, b);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        for (size_t q = 0; q < n; ++q) G[q * n + l] = G[l * n + q] = nan;
        b[l] = nan;
        NnlsFromZero path;
        path.record(G.data(), b.data(), n, l, tolerance, scale);

        for (int trial = 0; trial < 12; ++trial) {
            Column& c = a[l];
            const double kind = rng.uniform();
            // The variable tied with: mostly the first to enter without l (the largest b_j /
            // sqrt(G_jj)), so that l's tie is decided against the running best of the test.
            size_t other = size_t(rng.uniform() * double(n));
            if (rng.uniform() < 0.7) {
                double top = 0;
                for (size_t j = 0; j < n; ++j) {
                    double gjj = 0, bj = 0;
                    for (size_t i = 0; i < rows; ++i) {
                        gjj += a[j][i] * a[j][i];
                        bj += a[j][i] * y[i];
                    }
                    if (j != l && gjj > 0 && bj / std::sqrt(gjj) > top) {
                        top = bj / std::sqrt(gjj);
                        other = j;
                    }
                }
            }
            if (kind < 0.15) {
                for (double& v : c) v = 0;  // a zero column: never eligible
            } else if (kind < 0.3 && other != l) {
                const double f = kind < 0.2 ? 1.0 : kind < 0.25 ? 2.0 : 0.5;  // ties with `other`
                for (size_t i = 0; i < rows; ++i) c[i] = f * a[other][i];
                ++ties;
            } else if (kind < 0.4) {
                for (size_t i = 0; i < rows; ++i) c[i] = 10 * std::max(0.0, y[i]);  // enters first
            } else if (kind < 0.5) {
                for (size_t i = 0; i < rows; ++i) c[i] = y[i] < 0 ? -y[i] : 0.0;  // gradient <= 0: never
            } else {
                const double brightness = std::exp(6 * rng.uniform() - 4);
                for (double& v : c) v = rng.uniform() < 0.3 ? 0.0 : brightness * rng.uniform();
            }
            std::vector<double> Gt, bt;
            gram(a, y, Gt, bt);
            std::vector<double> x_plain(n, 0.0), x_path(n, 1.0);
            const NnlsReport plain = nnls_gram(Gt.data(), bt.data(), n, x_plain.data(), tolerance, scale);
            size_t resumed = 0;
            const NnlsReport fast = path.solve(Gt.data(), bt.data(), x_path.data(), &resumed);
            CHECK(std::memcmp(x_plain.data(), x_path.data(), n * sizeof(double)) == 0);
            CHECK(plain.iterations == fast.iterations);
            CHECK(plain.converged == fast.converged);
            CHECK(plain.blocked == fast.blocked);
            ++compared;
            if (resumed == 0)
                ++first;
            else if (x_plain[l] > 0 && resumed > 0)
                ++late;
            else if (x_plain[l] == 0)
                ++never;
        }
    }
    // Every case occurred: l entering at the first step, entering later, and never entering.
    CHECK(compared == 160 * 12);
    CHECK(first > 50);
    CHECK(late > 50);
    CHECK(never > 50);
    CHECK(ties > 50);
}
