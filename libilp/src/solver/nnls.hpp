// Non-negative least squares (Lawson & Hanson's active-set method) in two shapes:
//  - nnls_gram: a small problem given by its Gram matrix G = A^T W A and b = A^T W y, solved
//    with a Cholesky factor of the passive set that is updated by one row/column per step
//    (O(p^2) per step instead of O(p^3)); warm-started from any non-negative x.
//  - nnls_all: every candidate of a LeastSquaresSystem (10^4-10^5 columns), without ever
//    forming the N_L x N_L Gram matrix: a working set grows by the candidates with the largest
//    positive gradient (one blocked pass A^T W r over the matrix per outer iteration), and the
//    working-set problem is solved by nnls_gram. Stops when the KKT conditions hold over all
//    candidates.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "ilp/progress.hpp"
#include "solver/least_squares_system.hpp"

namespace ilp::solver {

struct NnlsReport {
    size_t iterations = 0;   // passive-set changes (nnls_gram) or outer passes (nnls_all)
    bool converged = false;  // KKT conditions met within tolerance
    size_t blocked = 0;      // nnls_gram / IncrementalNnls: variables left out at the end as numerically
                             // dependent on the passive set (their gradient was not tested)
};

// min_x 1/2 x^T G x - b^T x subject to x >= 0. G is n x n, column-major, symmetric positive
// semi-definite. `x` holds the warm start on entry (negative entries are clipped) and the
// solution on exit. A variable j is considered optimal at zero when b_j - (Gx)_j <=
// tolerance * sqrt(G_jj) * scale (scale: e.g. the norm of y, so the test is scale-free).
NnlsReport nnls_gram(const double* G, const double* b, size_t n, double* x, double tolerance,
                     double scale);

// nnls_gram from x = 0 for many problems that differ only in one variable l's Gram row and
// column and right-hand side (a light's trial points, every other light fixed). record() runs
// Lawson-Hanson once with l left out and keeps its state at every outer iteration; solve()
// finds the first iteration whose entering test l would change (l at zero takes part in
// nothing else) and resumes the ordinary algorithm from that state. The result is nnls_gram's
// (x and report) bit for bit: every operation after the resumption is nnls_gram's own, and
// every one before it is the recorded one.
class NnlsFromZero {
public:
    NnlsFromZero();
    ~NnlsFromZero();
    NnlsFromZero(NnlsFromZero&&) noexcept;
    NnlsFromZero& operator=(NnlsFromZero&&) noexcept;
    NnlsFromZero(const NnlsFromZero&) = delete;
    NnlsFromZero& operator=(const NnlsFromZero&) = delete;

    // G: n x n as for nnls_gram; its row and column l and b[l] are not read.
    void record(const double* G, const double* b, size_t n, size_t l, double tolerance, double scale);
    // nnls_gram(G, b, n, x, tolerance, scale) with x = 0 on entry, for G and b equal to the
    // recorded ones outside l's row/column and b[l] (x: n entries, written). resumed_at (if
    // given): the snapshot resumed from (the number of snapshots: the recorded end was used).
    NnlsReport solve(const double* G, const double* b, double* x, size_t* resumed_at = nullptr);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// An NNLS problem in Gram form whose variables come and go, kept solved between changes: the
// Cholesky factor of the passive set persists, so removing or appending a variable and solving
// again costs O(n^2) (plus the Lawson-Hanson steps the change causes) instead of the O(n^3) of
// factoring afresh. The light tree drops two lights and adds one per level; nnls_all appends
// candidates and drops those at zero on every outer pass. Same optimality test as nnls_gram.
class IncrementalNnls {
public:
    IncrementalNnls(double tolerance, double scale, size_t capacity = 16);
    ~IncrementalNnls();
    IncrementalNnls(const IncrementalNnls&);
    IncrementalNnls& operator=(const IncrementalNnls&);
    IncrementalNnls(IncrementalNnls&&) noexcept;
    IncrementalNnls& operator=(IncrementalNnls&&) noexcept;

    // *this = o, reusing this object's storage where the capacities agree (no allocation once
    // warm) and copying only what the solver reads: for a scratch copy of one problem taken
    // per trial (the same state, the same results bit for bit).
    void copy_from(const IncrementalNnls& o);
    // copy_from(o) for a copy of o on which only append() and solve() ran since (they leave the
    // Gram entries of o's variables alone): those entries are not copied again.
    void restore_from(const IncrementalNnls& o);

    size_t size() const { return n_; }
    // Appends a variable at zero: g[m] = G(new, m) for the current variables m < size(), gjj its
    // own Gram entry, bj its right-hand side.
    void append(const double* g, double gjj, double bj);
    // Removes variable i; the last variable takes its index.
    void remove(size_t i);
    // Sets the current point (entries <= 0 become 0; the positive ones are factored in order, a
    // numerically dependent one is set to 0) without solving.
    void set_x(const double* x);
    // Solves from the current point.
    NnlsReport solve();

    double x(size_t i) const { return x_[i]; }
    double b(size_t i) const { return b_[i]; }
    double gram(size_t i, size_t j) const { return g_[i * cap_ + j]; }
    // |y|^2_W - 2 b.x + x.G x (>= 0) at the current x, given yy = |y|^2_W.
    double squared_error(double yy) const;

private:
    struct Factor;
    struct Scratch;  // solve()'s working vectors, kept so that a solve allocates nothing once warm
    double tol_, scale_;
    size_t n_ = 0, cap_;
    std::vector<double> g_, b_, x_;
    std::vector<char> passive_;
    std::unique_ptr<Factor> chol_;
    std::unique_ptr<Scratch> scratch_;  // not copied (its contents are not read across solves)
    // The passive set's solution is x (the last solve converged, and only appends came since,
    // which leave the factor and x alone): the next solve need not re-solve it first.
    bool solved_ = false;
};

struct SparseSolution {
    std::vector<uint32_t> index;  // candidates with a non-zero presence factor in some channel
    std::vector<Rgb3> a;          // their presence factors
};

struct NnlsAllOptions {
    double tolerance = 1e-5;        // KKT tolerance, relative (see nnls_gram)
    size_t max_outer = 500;
    std::vector<uint32_t> warm;     // optional starting working set
};

SparseSolution nnls_all(const LeastSquaresSystem& system, const NnlsAllOptions& options,
                        NnlsReport* report = nullptr, const Progress& progress = {});

}  // namespace ilp::solver
