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
#include <vector>

#include "ilp/progress.hpp"
#include "solver/least_squares_system.hpp"

namespace ilp::solver {

struct NnlsReport {
    size_t iterations = 0;   // passive-set changes (nnls_gram) or outer passes (nnls_all)
    bool converged = false;  // KKT conditions met within tolerance
};

// min_x 1/2 x^T G x - b^T x subject to x >= 0. G is n x n, column-major, symmetric positive
// semi-definite. `x` holds the warm start on entry (negative entries are clipped) and the
// solution on exit. A variable j is considered optimal at zero when b_j - (Gx)_j <=
// tolerance * sqrt(G_jj) * scale (scale: e.g. the norm of y, so the test is scale-free).
NnlsReport nnls_gram(const double* G, const double* b, size_t n, double* x, double tolerance,
                     double scale);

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
