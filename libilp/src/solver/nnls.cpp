#include "solver/nnls.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>

#include <Eigen/Dense>

#include "parallel/parallel_for.hpp"

namespace ilp::solver {

// Not in the anonymous namespace: IncrementalNnls::Factor (declared in nnls.hpp, so it has
// external linkage) derives from it, and a base with internal linkage is an error under -Werror
// (-Wsubobject-linkage) whenever this file is not the main file, as in a unity build.
namespace nnls_detail {

// Lower-triangular L with L L^T = G restricted to the passive set, kept in the order the
// variables entered. Row-major with a fixed stride so rows can be appended and deleted in place.
// G is read as G[j * ld + m] (symmetric, so row and column order agree).
class ActiveCholesky {
public:
    explicit ActiveCholesky(size_t capacity) : cap_(std::max<size_t>(capacity, 1)), l_(cap_ * cap_) {}

    size_t size() const { return members_.size(); }
    size_t member(size_t r) const { return members_[r]; }
    size_t capacity() const { return cap_; }

    // A larger stride, contents kept.
    void reserve(size_t capacity) {
        if (capacity <= cap_) return;
        std::vector<double> l(capacity * capacity);
        for (size_t r = 0; r < members_.size(); ++r)
            std::copy(&l_[r * cap_], &l_[r * cap_] + r + 1, &l[r * capacity]);
        l_.swap(l);
        cap_ = capacity;
    }

    // Becomes a copy of `o` in every entry that is ever read (the rows' used parts), reusing
    // this factor's storage: for a scratch copy taken many times over.
    void copy_from(const ActiveCholesky& o) {
        if (cap_ != o.cap_ || l_.size() != o.l_.size()) {
            *this = o;
            return;
        }
        members_ = o.members_;
        for (size_t r = 0; r < o.members_.size(); ++r)
            std::copy(&o.l_[r * cap_], &o.l_[r * cap_] + r + 1, &l_[r * cap_]);
        fwd_valid_ = std::min(o.fwd_valid_, o.members_.size());
        fwd_.assign(o.fwd_.begin(), o.fwd_.begin() + static_cast<std::ptrdiff_t>(std::min(o.fwd_.size(), fwd_valid_)));
        fwd_rhs_.assign(o.fwd_rhs_.begin(),
                        o.fwd_rhs_.begin() + static_cast<std::ptrdiff_t>(std::min(o.fwd_rhs_.size(), fwd_valid_)));
    }

    // Variable `from` is now called `to` (the caller moved it).
    void rename(size_t from, size_t to) {
        for (size_t& m : members_)
            if (m == from) m = to;
    }

    // Appends variable j. Returns false (and changes nothing) when its column is numerically
    // dependent on the passive set: LH would then cycle on rounding noise.
    bool add(size_t j, const double* G, size_t ld) {
        const size_t k = members_.size();
        double* row = &l_[k * cap_];
        double s = G[j * ld + j];
        const double gjj = s;
        forward(0, k, row, [&](size_t r) { return G[j * ld + members_[r]]; }, [&](double v) { s -= v * v; });
        if (!(s > 1e-11 * gjj) || !(gjj > 0)) return false;
        row[k] = std::sqrt(s);
        members_.push_back(j);
        return true;
    }

    // Deletes the variable at position pos; Givens rotations on neighbouring columns restore
    // the triangular shape (O(p^2)). Rotation r (columns r and r + 1, rows >= r) is set by row
    // r as the rotations before it left that row, so the rows can be finished one at a time:
    // row rr takes rotations pos..rr-1 in order, then sets and takes rotation rr. Every entry
    // sees the same operations in the same order as rotating column pair by column pair (the
    // same values bit for bit), but the factor is read along its rows: a column pair's walk
    // down rows cap_ doubles apart missed the cache on every entry.
    void remove(size_t pos) {
        const size_t k = members_.size();
        fwd_valid_ = std::min(fwd_valid_, pos);
        rot_c_.resize(k);
        rot_s_.resize(k);
        const double* rc = rot_c_.data();
        const double* rs = rot_s_.data();
        auto rotate = [&](double* row, size_t r) {
            const double x = row[r], y = row[r + 1];
            row[r] = rc[r] * x + rs[r] * y;
            row[r + 1] = -rs[r] * x + rc[r] * y;
        };
        // Row rr's own rotation, set from the row and applied to it (its new off-diagonal is 0).
        auto finish = [&](double* row, size_t rr) {
            const double a = row[rr], b = row[rr + 1];
            const double h = std::hypot(a, b);
            const double c = a / h, s = b / h;
            rot_c_[rr] = c;
            rot_s_[rr] = s;
            row[rr] = c * a + s * b;
            row[rr + 1] = 0;
        };
        // Rows move up first (row rr + 1's old contents are read before it is overwritten).
        auto shift = [&](size_t rr) {
            std::copy(&l_[(rr + 1) * cap_], &l_[(rr + 1) * cap_] + rr + 2, &l_[rr * cap_]);
            return &l_[rr * cap_];
        };
        if (k - pos < kRowWiseRemove) {
            // Few rows (they stay in cache): rotation by rotation down the column pair, the
            // operations the row-wise order does per entry (same bits), vectorised across rows.
            for (size_t r = pos; r + 1 < k; ++r) shift(r);
            for (size_t r = pos; r + 1 < k; ++r) {
                finish(&l_[r * cap_], r);
                for (size_t row = r + 1; row + 1 < k; ++row) rotate(&l_[row * cap_], r);
            }
            members_.erase(members_.begin() + static_cast<std::ptrdiff_t>(pos));
            return;
        }
        size_t rr = pos;
        // Four rows at a time through the rotations they all take: four independent chains
        // (one row's rotations depend on each other), each row still in rotation order.
        for (; rr + 4 < k; rr += 4) {
            double* r0 = shift(rr);
            double* r1 = shift(rr + 1);
            double* r2 = shift(rr + 2);
            double* r3 = shift(rr + 3);
            for (size_t r = pos; r < rr; ++r) {
                rotate(r0, r);
                rotate(r1, r);
                rotate(r2, r);
                rotate(r3, r);
            }
            finish(r0, rr);
            rotate(r1, rr);
            finish(r1, rr + 1);
            rotate(r2, rr);
            rotate(r2, rr + 1);
            finish(r2, rr + 2);
            rotate(r3, rr);
            rotate(r3, rr + 1);
            rotate(r3, rr + 2);
            finish(r3, rr + 3);
        }
        for (; rr + 1 < k; ++rr) {
            double* row = shift(rr);
            for (size_t r = pos; r < rr; ++r) rotate(row, r);
            finish(row, rr);
        }
        members_.erase(members_.begin() + static_cast<std::ptrdiff_t>(pos));
    }

    // z = G_PP^{-1} rhs (both in member order). Both triangular solves walk rows of L (the
    // back substitution as row updates): reading L by columns strides through memory and was
    // most of nnls_all's time at 1,000+ passive variables.
    //
    // The forward half is kept between calls: its row r depends only on L's rows 0..r and
    // rhs[0..r], so after a variable was appended (rows unchanged) or removed at position pos
    // (rows before pos unchanged) only the rows from the first changed one on are recomputed,
    // with the same operations as a full pass (the same values, bit for bit). A row counts as
    // unchanged when its right-hand side is the same bit pattern as the cached one's.
    void solve(const std::vector<double>& rhs, std::vector<double>& z) const {
        const size_t k = members_.size();
        size_t r0 = std::min(fwd_valid_, k);
        if (r0 > 0 && std::memcmp(rhs.data(), fwd_rhs_.data(), r0 * sizeof(double)) != 0) {
            size_t same = 0;
            while (same < r0 && std::memcmp(&rhs[same], &fwd_rhs_[same], sizeof(double)) == 0) ++same;
            r0 = same;
        }
        fwd_.resize(std::max(fwd_.size(), k));
        fwd_rhs_.resize(std::max(fwd_rhs_.size(), k));
        forward(r0, k, fwd_.data(), [&](size_t r) { return rhs[r]; }, [](double) {});
        for (size_t r = r0; r < k; ++r) fwd_rhs_[r] = rhs[r];
        fwd_valid_ = k;
        z.assign(fwd_.begin(), fwd_.begin() + static_cast<std::ptrdiff_t>(k));
        for (size_t r = k; r-- > 0;) {
            const double* lr = &l_[r * cap_];
            const double zr = z[r] / lr[r];
            z[r] = zr;
            double* zp = z.data();
            for (size_t c = 0; c < r; ++c) zp[c] -= lr[c] * zr;
        }
    }

    // Row r's used part (entries 0..r).
    const double* row(size_t r) const { return &l_[r * cap_]; }
    // Becomes the factor whose members are members[0..k) and whose rows are `packed` (row r's
    // r + 1 entries after row r - 1's): a state saved through member() and row().
    void load(const size_t* members, size_t k, const double* packed) {
        reserve(k);
        members_.assign(members, members + k);
        for (size_t r = 0; r < k; ++r, packed += r) std::copy(packed, packed + r + 1, &l_[r * cap_]);
        fwd_valid_ = 0;
    }

    // Forward substitution over rows [r0, r1): out[r] = (rhs(r) - dot(L_r, out, r)) / L_r[r],
    // done(out[r]) called in row order. Rows 4q..4q+3 share dot()'s whole 4-entry chunks
    // (q of them: [0, 4q)), so a group's four sums run side by side (four independent chains
    // instead of one waiting on the next), each then finished with its own tail (its entries
    // from 4q on, in order): the same operations as dot() row by row, so the same bits.
    template <class Rhs, class Done>
    void forward(size_t r0, size_t r1, double* out, Rhs rhs, Done done) const {
        size_t r = r0;
        auto single = [&](size_t row) {
            const double* lr = &l_[row * cap_];
            const double v = (rhs(row) - dot(lr, out, row)) / lr[row];
            out[row] = v;
            done(v);
        };
        for (; r < r1 && r % 4 != 0; ++r) single(r);
        for (; r + 4 <= r1; r += 4) {
            const double* l0 = &l_[r * cap_];
            const double* l1 = &l_[(r + 1) * cap_];
            const double* l2 = &l_[(r + 2) * cap_];
            const double* l3 = &l_[(r + 3) * cap_];
            double a0 = 0, a1 = 0, a2 = 0, a3 = 0, b0 = 0, b1 = 0, b2 = 0, b3 = 0;
            double c0 = 0, c1 = 0, c2 = 0, c3 = 0, d0 = 0, d1 = 0, d2 = 0, d3 = 0;
            for (size_t c = 0; c < r; c += 4) {
                const double o0 = out[c], o1 = out[c + 1], o2 = out[c + 2], o3 = out[c + 3];
                a0 += l0[c] * o0;
                a1 += l0[c + 1] * o1;
                a2 += l0[c + 2] * o2;
                a3 += l0[c + 3] * o3;
                b0 += l1[c] * o0;
                b1 += l1[c + 1] * o1;
                b2 += l1[c + 2] * o2;
                b3 += l1[c + 3] * o3;
                c0 += l2[c] * o0;
                c1 += l2[c + 1] * o1;
                c2 += l2[c + 2] * o2;
                c3 += l2[c + 3] * o3;
                d0 += l3[c] * o0;
                d1 += l3[c + 1] * o1;
                d2 += l3[c + 2] * o2;
                d3 += l3[c + 3] * o3;
            }
            double s0 = (a0 + a1) + (a2 + a3);
            const double v0 = (rhs(r) - s0) / l0[r];
            out[r] = v0;
            done(v0);
            double s1 = (b0 + b1) + (b2 + b3);
            s1 += l1[r] * out[r];
            const double v1 = (rhs(r + 1) - s1) / l1[r + 1];
            out[r + 1] = v1;
            done(v1);
            double s2 = (c0 + c1) + (c2 + c3);
            s2 += l2[r] * out[r];
            s2 += l2[r + 1] * out[r + 1];
            const double v2 = (rhs(r + 2) - s2) / l2[r + 2];
            out[r + 2] = v2;
            done(v2);
            double s3 = (d0 + d1) + (d2 + d3);
            s3 += l3[r] * out[r];
            s3 += l3[r + 1] * out[r + 1];
            s3 += l3[r + 2] * out[r + 2];
            const double v3 = (rhs(r + 3) - s3) / l3[r + 3];
            out[r + 3] = v3;
            done(v3);
        }
        for (; r < r1; ++r) single(r);
    }

    // sum_c a[c] b[c], four partial sums (vectorisable; a fixed order).
    static double dot(const double* a, const double* b, size_t n) {
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
        size_t c = 0;
        for (; c + 4 <= n; c += 4) {
            s0 += a[c] * b[c];
            s1 += a[c + 1] * b[c + 1];
            s2 += a[c + 2] * b[c + 2];
            s3 += a[c + 3] * b[c + 3];
        }
        double s = (s0 + s1) + (s2 + s3);
        for (; c < n; ++c) s += a[c] * b[c];
        return s;
    }

private:
    size_t cap_;
    std::vector<double> l_;
    std::vector<size_t> members_;
    // solve()'s forward substitution: fwd_[r] for the rows r < fwd_valid_, from fwd_rhs_[r].
    mutable std::vector<double> fwd_, fwd_rhs_;
    mutable size_t fwd_valid_ = 0;
    std::vector<double> rot_c_, rot_s_;  // remove()'s rotations (scratch)
    // remove() walks the factor row by row from this many rows to rotate on.
    static constexpr size_t kRowWiseRemove = 48;
};

// (nnls_detail: NnlsFromZero::Impl holds one.) lawson_hanson_loop's working vectors (their contents are not read across calls): kept by a
// caller that solves many times, so that a call allocates nothing once warm.
struct LawsonHansonScratch {
    std::vector<double> rhs, z, x_at, gradient;
    std::vector<size_t> member_at, eligible;
};

}  // namespace nnls_detail

using nnls_detail::ActiveCholesky;
using nnls_detail::LawsonHansonScratch;

namespace {

// Lawson-Hanson from a state whose passive set is factored in `chol` (x > 0 there, 0 elsewhere):
// re-solves the passive set, restores feasibility, then lets KKT violators enter one at a time.
// G is read as G[j * ld + m].
//
// The loop is written once for two uses: the ordinary solve (NoObserver: no extra operation)
// and NnlsFromZero's recording and resumption. An Observer with kActive set sees the state at
// the top of every outer iteration (at_iteration), leaves its variable `excluded` out of the
// entering test and sees the selection's running best just before that variable's place in
// the scan (before_excluded). `iter0`, `blocked` and `report` give the iteration to start at;
// `initial_solve` says whether the passive set is re-solved and made feasible first.
struct NoObserver {
    static constexpr bool kActive = false;
    size_t excluded = 0;
    void at_iteration(size_t, const ActiveCholesky&, const double*, const std::vector<char>&, const NnlsReport&) {}
    void before_excluded(size_t, double) {}
    void finished(size_t) {}
};

template <class Observer>
NnlsReport lawson_hanson_loop(const double* G, size_t ld, const double* b, size_t n, double* x, ActiveCholesky& chol,
                              std::vector<char>& passive, std::vector<char>& blocked, size_t iter0,
                              bool initial_solve, NnlsReport report, double tolerance, double scale,
                              Observer& observer, LawsonHansonScratch& scratch) {
    std::vector<double>&rhs = scratch.rhs, &z = scratch.z, &x_at = scratch.x_at, &gradient = scratch.gradient;
    std::vector<size_t>&member_at = scratch.member_at, &eligible = scratch.eligible;
    auto solve_passive = [&] {
        rhs.resize(chol.size());
        for (size_t r = 0; r < chol.size(); ++r) rhs[r] = b[chol.member(r)];
        chol.solve(rhs, z);
    };
    // LH inner loop: move from x towards the passive least-squares solution z, dropping the
    // variables that would turn negative, until z itself is feasible.
    auto make_feasible = [&] {
        for (;;) {
            double alpha = 2;
            for (size_t r = 0; r < chol.size(); ++r) {
                if (z[r] > 0) continue;
                double xq = x[chol.member(r)];
                alpha = std::min(alpha, xq / (xq - z[r]));
            }
            if (alpha > 1) {
                for (size_t r = 0; r < chol.size(); ++r) x[chol.member(r)] = z[r];
                return;
            }
            for (size_t r = 0; r < chol.size(); ++r) {
                size_t q = chol.member(r);
                x[q] += alpha * (z[r] - x[q]);
            }
            bool removed = false;
            for (size_t r = chol.size(); r-- > 0;) {
                size_t q = chol.member(r);
                if (x[q] <= 0 || (z[r] <= 0 && x[q] <= 1e-14 * std::fabs(z[r]))) {
                    x[q] = 0;
                    passive[q] = 0;
                    chol.remove(r);
                    removed = true;
                }
            }
            if (!removed) {
                // Rounding left the blocking variable a hair above zero: drop the smallest ratio.
                size_t best = 0;
                double best_ratio = INFINITY;
                for (size_t r = 0; r < chol.size(); ++r)
                    if (z[r] <= 0 && x[chol.member(r)] < best_ratio) {
                        best_ratio = x[chol.member(r)];
                        best = r;
                    }
                size_t q = chol.member(best);
                x[q] = 0;
                passive[q] = 0;
                chol.remove(best);
            }
            solve_passive();
            ++report.iterations;
        }
    };

    if (initial_solve && chol.size() > 0) {
        solve_passive();
        make_feasible();
    }
    const size_t max_iterations = 3 * n + 30;
    size_t iter = iter0;
    for (; iter < max_iterations; ++iter) {
        if constexpr (Observer::kActive) observer.at_iteration(iter, chol, x, blocked, report);
        // The most violated variable enters. Candidates with parallel columns (one a dimmer copy
        // of the other) score the same up to rounding; the brighter one (larger G_jj, smaller
        // factor) is preferred, so that which copy enters (and so the size of the largest factor,
        // which P_initial's threshold is relative to) does not hinge on rounding or on the order
        // of the variables.
        size_t best = n;
        double best_score = 0;
        // The passive members and their values gathered once (the same sums in the same order).
        const size_t np = chol.size();
        member_at.resize(np);
        x_at.resize(np);
        for (size_t r = 0; r < np; ++r) {
            member_at[r] = chol.member(r);
            x_at[r] = x[member_at[r]];
        }
        // The gradients of the variables that may enter, four at a time: each one's sum runs
        // over r in order as before (the same values bit for bit), but four independent chains
        // keep the pipeline busy where one chain waited on each subtraction.
        eligible.clear();
        for (size_t j = 0; j < n; ++j)
            if (!passive[j] && !blocked[j] && G[j * ld + j] > 0) {
                if constexpr (Observer::kActive)
                    if (j == observer.excluded) continue;
                eligible.push_back(j);
            }
        const size_t ne = eligible.size();
        gradient.resize(ne);
        size_t e = 0;
        for (; e + 4 <= ne; e += 4) {
            const double* g0 = G + eligible[e] * ld;
            const double* g1 = G + eligible[e + 1] * ld;
            const double* g2 = G + eligible[e + 2] * ld;
            const double* g3 = G + eligible[e + 3] * ld;
            double w0 = b[eligible[e]], w1 = b[eligible[e + 1]], w2 = b[eligible[e + 2]], w3 = b[eligible[e + 3]];
            for (size_t r = 0; r < np; ++r) {
                const size_t m = member_at[r];
                const double xr = x_at[r];
                w0 -= g0[m] * xr;
                w1 -= g1[m] * xr;
                w2 -= g2[m] * xr;
                w3 -= g3[m] * xr;
            }
            gradient[e] = w0;
            gradient[e + 1] = w1;
            gradient[e + 2] = w2;
            gradient[e + 3] = w3;
        }
        for (; e < ne; ++e) {
            const double* gj = G + eligible[e] * ld;
            double wj = b[eligible[e]];
            for (size_t r = 0; r < np; ++r) wj -= gj[member_at[r]] * x_at[r];
            gradient[e] = wj;
        }
        [[maybe_unused]] bool noted = false;
        for (size_t t = 0; t < ne; ++t) {
            const size_t j = eligible[t];
            if constexpr (Observer::kActive)
                if (!noted && j > observer.excluded) {
                    observer.before_excluded(best, best_score);
                    noted = true;
                }
            const double gjj = G[j * ld + j];
            const double wj = gradient[t];
            double sj = std::sqrt(gjj);
            if (wj <= tolerance * sj * scale) continue;
            double score = wj / sj;
            const bool tie = best < n && std::fabs(score - best_score) <= 1e-9 * best_score;
            if (tie ? gjj > G[best * ld + best] : score > best_score) {
                best_score = std::max(score, best_score);
                best = j;
            }
        }
        if constexpr (Observer::kActive)
            if (!noted) observer.before_excluded(best, best_score);
        if (best == n) {
            report.converged = true;
            report.blocked = size_t(std::count(blocked.begin(), blocked.end(), char(1)));
            break;
        }
        ++report.iterations;
        if (!chol.add(best, G, ld)) {
            blocked[best] = 1;
            continue;
        }
        passive[best] = 1;
        solve_passive();
        if (!(z.back() > 0)) {
            // The gradient said "enter" but the passive solve says "stay at zero": rounding.
            chol.remove(chol.size() - 1);
            passive[best] = 0;
            blocked[best] = 1;
            continue;
        }
        make_feasible();
        std::fill(blocked.begin(), blocked.end(), 0);
    }
    if constexpr (Observer::kActive) observer.finished(iter);
    return report;
}

NnlsReport lawson_hanson(const double* G, size_t ld, const double* b, size_t n, double* x, ActiveCholesky& chol,
                         std::vector<char>& passive, double tolerance, double scale) {
    std::vector<char> blocked(n, 0);
    NoObserver none;
    LawsonHansonScratch scratch;
    return lawson_hanson_loop(G, ld, b, n, x, chol, passive, blocked, 0, true, NnlsReport{}, tolerance, scale, none,
                              scratch);
}

}  // namespace

NnlsReport nnls_gram(const double* G, const double* b, size_t n, double* x, double tolerance,
                     double scale) {
    for (size_t j = 0; j < n; ++j)
        if (!(x[j] > 0) || !(G[j * n + j] > 0)) x[j] = 0;
    ActiveCholesky chol(n);
    std::vector<char> passive(n, 0);
    for (size_t j = 0; j < n; ++j)
        if (x[j] > 0) {
            if (chol.add(j, G, n))
                passive[j] = 1;
            else
                x[j] = 0;
        }
    return lawson_hanson(G, n, b, n, x, chol, passive, tolerance, scale);
}

// The recorded path: one snapshot per outer iteration of lawson_hanson_loop on the problem
// with variable l left out, taken at the top of the iteration (before the entering test).
struct NnlsFromZero::Impl {
    size_t n = 0, l = 0;
    double tolerance = 0, scale = 0;
    // Per snapshot s: the iteration, report.iterations, the passive members (in factor order),
    // their x, the factor's rows, the blocked flags, and the entering test's running best just
    // before l's place in the scan (best_before[s] == n: none yet).
    std::vector<size_t> iter, iterations, member_begin, row_begin;
    std::vector<size_t> members;
    std::vector<double> x_at, rows;
    std::vector<char> blocked;
    std::vector<size_t> best_before;
    std::vector<double> best_score_before;
    std::vector<double> final_x;
    NnlsReport final_report;
    // solve()'s scratch
    ActiveCholesky chol{1};
    std::vector<char> passive, blocked_now;
    LawsonHansonScratch scratch;

    size_t snapshots() const { return iter.size(); }

    struct Recorder {
        static constexpr bool kActive = true;
        size_t excluded;
        Impl* path;
        void at_iteration(size_t it, const ActiveCholesky& c, const double* x, const std::vector<char>& blk,
                          const NnlsReport& report) {
            Impl& p = *path;
            p.iter.push_back(it);
            p.iterations.push_back(report.iterations);
            p.member_begin.push_back(p.members.size());
            p.row_begin.push_back(p.rows.size());
            for (size_t r = 0; r < c.size(); ++r) {
                p.members.push_back(c.member(r));
                p.x_at.push_back(x[c.member(r)]);
                p.rows.insert(p.rows.end(), c.row(r), c.row(r) + r + 1);
            }
            p.blocked.insert(p.blocked.end(), blk.begin(), blk.end());
        }
        void before_excluded(size_t best, double best_score) {
            path->best_before.push_back(best);
            path->best_score_before.push_back(best_score);
        }
        void finished(size_t) {}
    };
};

NnlsFromZero::NnlsFromZero() : impl_(std::make_unique<Impl>()) {}
NnlsFromZero::~NnlsFromZero() = default;
NnlsFromZero::NnlsFromZero(NnlsFromZero&&) noexcept = default;
NnlsFromZero& NnlsFromZero::operator=(NnlsFromZero&&) noexcept = default;

void NnlsFromZero::record(const double* G, const double* b, size_t n, size_t l, double tolerance, double scale) {
    Impl& p = *impl_;
    p = Impl();
    p.n = n;
    p.l = l;
    p.tolerance = tolerance;
    p.scale = scale;
    p.final_x.assign(n, 0.0);
    ActiveCholesky chol(n);
    std::vector<char> passive(n, 0), blocked(n, 0);
    Impl::Recorder recorder{l, &p};
    p.final_report = lawson_hanson_loop(G, n, b, n, p.final_x.data(), chol, passive, blocked, 0, true, NnlsReport{},
                                        tolerance, scale, recorder, p.scratch);
    p.chol = ActiveCholesky(n);
    p.passive.assign(n, 0);
    p.blocked_now.assign(n, 0);
}

NnlsReport NnlsFromZero::solve(const double* G, const double* b, double* x, size_t* resumed_at) {
    Impl& p = *impl_;
    const size_t n = p.n, l = p.l, count = p.snapshots();
    // The first snapshot whose entering test l would change (count: none). While l is at zero
    // and outside the passive set, every other operation of the k-variable solve is the
    // recorded one; l only takes part in the entering test, with the gradient and comparisons
    // of lawson_hanson_loop (the same operations in the same order).
    size_t s = count;
    const double gll = G[l * n + l];
    if (gll > 0) {
        const double sl = std::sqrt(gll);
        for (s = 0; s < count; ++s) {
            const size_t m0 = p.member_begin[s], np = (s + 1 < count ? p.member_begin[s + 1] : p.members.size()) - m0;
            const double* gl = G + l * n;
            double wl = b[l];
            for (size_t r = 0; r < np; ++r) wl -= gl[p.members[m0 + r]] * p.x_at[m0 + r];
            if (wl <= p.tolerance * sl * p.scale) continue;
            const double score = wl / sl;
            const size_t best = p.best_before[s];
            const double best_score = p.best_score_before[s];
            const bool tie = best < n && std::fabs(score - best_score) <= 1e-9 * best_score;
            if (tie ? gll > G[best * n + best] : score > best_score) break;
        }
    }
    if (resumed_at) *resumed_at = s;
    if (s == count) {
        std::copy(p.final_x.begin(), p.final_x.end(), x);
        return p.final_report;
    }
    const size_t m0 = p.member_begin[s], np = (s + 1 < count ? p.member_begin[s + 1] : p.members.size()) - m0;
    p.chol.load(&p.members[m0], np, &p.rows[p.row_begin[s]]);
    std::fill(x, x + n, 0.0);
    std::fill(p.passive.begin(), p.passive.end(), char(0));
    for (size_t r = 0; r < np; ++r) {
        x[p.members[m0 + r]] = p.x_at[m0 + r];
        p.passive[p.members[m0 + r]] = 1;
    }
    std::copy(p.blocked.begin() + static_cast<std::ptrdiff_t>(s * n),
              p.blocked.begin() + static_cast<std::ptrdiff_t>((s + 1) * n), p.blocked_now.begin());
    NnlsReport report;
    report.iterations = p.iterations[s];
    NoObserver none;
    return lawson_hanson_loop(G, n, b, n, x, p.chol, p.passive, p.blocked_now, p.iter[s], false, report, p.tolerance,
                              p.scale, none, p.scratch);
}

struct IncrementalNnls::Factor : ActiveCholesky {
    using ActiveCholesky::ActiveCholesky;
};

struct IncrementalNnls::Scratch {
    LawsonHansonScratch lawson_hanson;
    std::vector<char> blocked;
};

IncrementalNnls::IncrementalNnls(double tolerance, double scale, size_t capacity)
    : tol_(tolerance), scale_(scale), cap_(std::max<size_t>(capacity, 4)), g_(cap_ * cap_, 0.0),
      chol_(std::make_unique<Factor>(cap_)) {}

IncrementalNnls::~IncrementalNnls() = default;
IncrementalNnls::IncrementalNnls(IncrementalNnls&&) noexcept = default;
IncrementalNnls& IncrementalNnls::operator=(IncrementalNnls&&) noexcept = default;

IncrementalNnls::IncrementalNnls(const IncrementalNnls& o)
    : tol_(o.tol_), scale_(o.scale_), n_(o.n_), cap_(o.cap_), g_(o.g_), b_(o.b_), x_(o.x_), passive_(o.passive_),
      chol_(std::make_unique<Factor>(*o.chol_)), solved_(o.solved_) {}

IncrementalNnls& IncrementalNnls::operator=(const IncrementalNnls& o) {
    if (this != &o) *this = IncrementalNnls(o);
    return *this;
}

void IncrementalNnls::copy_from(const IncrementalNnls& o) {
    if (this != &o && chol_ && cap_ == o.cap_)
        for (size_t m = 0; m < o.n_; ++m) std::copy(&o.g_[m * cap_], &o.g_[m * cap_] + o.n_, &g_[m * cap_]);
    restore_from(o);  // the rest of the state (or everything, where the storage does not fit)
}

void IncrementalNnls::restore_from(const IncrementalNnls& o) {
    if (this == &o) return;
    if (!chol_ || cap_ != o.cap_) {
        *this = o;
        return;
    }
    tol_ = o.tol_;
    scale_ = o.scale_;
    n_ = o.n_;
    b_ = o.b_;
    x_ = o.x_;
    passive_ = o.passive_;
    chol_->copy_from(*o.chol_);
    solved_ = o.solved_;
}

void IncrementalNnls::append(const double* g, double gjj, double bj) {
    if (n_ == cap_) {
        const size_t cap = 2 * cap_;
        std::vector<double> grown(cap * cap, 0.0);
        for (size_t m = 0; m < n_; ++m) std::copy(&g_[m * cap_], &g_[m * cap_] + n_, &grown[m * cap]);
        g_.swap(grown);
        cap_ = cap;
        chol_->reserve(cap);
    }
    const size_t j = n_;
    for (size_t m = 0; m < j; ++m) g_[j * cap_ + m] = g_[m * cap_ + j] = g[m];
    g_[j * cap_ + j] = gjj;
    b_.push_back(bj);
    x_.push_back(0.0);
    passive_.push_back(0);
    ++n_;
}

void IncrementalNnls::remove(size_t i) {
    solved_ = false;
    if (passive_[i])
        for (size_t r = 0; r < chol_->size(); ++r)
            if (chol_->member(r) == i) {
                chol_->remove(r);
                break;
            }
    const size_t last = n_ - 1;
    if (i != last) {
        const double diag = g_[last * cap_ + last];
        for (size_t m = 0; m < n_; ++m) g_[i * cap_ + m] = g_[last * cap_ + m];
        for (size_t m = 0; m < n_; ++m) g_[m * cap_ + i] = g_[i * cap_ + m];
        g_[i * cap_ + i] = diag;
        b_[i] = b_[last];
        x_[i] = x_[last];
        passive_[i] = passive_[last];
        chol_->rename(last, i);
    }
    for (size_t m = 0; m < n_; ++m) g_[last * cap_ + m] = g_[m * cap_ + last] = 0.0;
    b_.pop_back();
    x_.pop_back();
    passive_.pop_back();
    --n_;
}

void IncrementalNnls::set_x(const double* x) {
    solved_ = false;
    *chol_ = Factor(cap_);
    for (size_t j = 0; j < n_; ++j) {
        x_[j] = x[j] > 0 && g_[j * cap_ + j] > 0 ? x[j] : 0.0;
        passive_[j] = 0;
        if (x_[j] > 0) {
            if (chol_->add(j, g_.data(), cap_))
                passive_[j] = 1;
            else
                x_[j] = 0;
        }
    }
}

NnlsReport IncrementalNnls::solve() {
    // lawson_hanson() with the working vectors kept: the same steps, bit for bit. Its first step
    // re-solves the passive set and makes it feasible; after a converged solve and appends only,
    // that gives back x itself (the same factor and right-hand side, so the same z, all > 0), so
    // it is skipped.
    if (!scratch_) scratch_ = std::make_unique<Scratch>();
    scratch_->blocked.assign(n_, 0);
    NoObserver none;
    const NnlsReport r = lawson_hanson_loop(g_.data(), cap_, b_.data(), n_, x_.data(), *chol_, passive_,
                                            scratch_->blocked, 0, !solved_, NnlsReport{}, tol_, scale_, none,
                                            scratch_->lawson_hanson);
    solved_ = r.converged;
    return r;
}

double IncrementalNnls::squared_error(double yy) const {
    double e = yy;
    for (size_t p = 0; p < n_; ++p) {
        if (x_[p] == 0) continue;
        double gx = 0;
        const double* gp = &g_[p * cap_];
        for (size_t q = 0; q < n_; ++q) gx += gp[q] * x_[q];
        e += x_[p] * (gx - 2 * b_[p]);
    }
    return std::max(0.0, e);
}

namespace {

// nnls_all's state: the working set, its factored problem per channel (one for a grey problem)
// and the gradient over every candidate, with one method per step of an outer pass.
class WorkingSetNnls {
public:
    WorkingSetNnls(const LeastSquaresSystem& system, const NnlsAllOptions& options)
        : system_(system), options_(options), channels_(system.grey() ? 1 : 3), in_work_(system.candidates(), 0),
          grad_(3 * system.candidates()), sqrt_w_(system.sensors()) {
        const size_t nl = system.candidates(), ns = system.sensors();
        for (int c = 0; c < 3; ++c) ynorm_[size_t(c)] = std::sqrt(system.yy()[size_t(c)]);
        for (int c = 0; c < channels_; ++c) sub_.emplace_back(1e-10, ynorm_[size_t(c)], 256);
        for (size_t j = 0; j < nl; ++j)
            for (int c = 0; c < 3; ++c) grad_[3 * j + size_t(c)] = float(system.b(j)[size_t(c)]);
        for (size_t i = 0; i < ns; ++i) sqrt_w_[i] = std::sqrt(system.weights3()[3 * i]);
    }

    double x(size_t a, int c) const { return sub_[size_t(std::min(c, channels_ - 1))].x(a); }

    // Candidates violating KKT, ranked per channel by their normalised gradient (the cosine
    // between column and residual); the best few of each channel, sorted, without repeats.
    std::vector<uint32_t> violators() const {
        const size_t nl = system_.candidates();
        std::vector<uint32_t> fresh;
        const size_t per_channel = 16 + work_.size() / 4;
        for (int c = 0; c < channels_; ++c) {
            std::vector<std::pair<float, uint32_t>> ranked;
            for (size_t j = 0; j < nl; ++j) {
                if (in_work_[j]) continue;
                double nj = system_.norm(j)[size_t(c)];
                if (!(nj > 0)) continue;
                double g = grad_[3 * j + size_t(c)];
                if (g > options_.tolerance * nj * ynorm_[size_t(c)]) ranked.emplace_back(float(g / nj), uint32_t(j));
            }
            auto better = [](const std::pair<float, uint32_t>& a, const std::pair<float, uint32_t>& b) {
                return a.first > b.first || (a.first == b.first && a.second < b.second);
            };
            if (ranked.size() > per_channel) {
                std::nth_element(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(per_channel),
                                 ranked.end(), better);
                ranked.resize(per_channel);
            }
            for (auto& v : ranked) fresh.push_back(v.second);
        }
        std::sort(fresh.begin(), fresh.end());
        fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
        return fresh;
    }

    // The candidates of `fresh` not in the working set yet.
    std::vector<uint32_t> new_ones(const std::vector<uint32_t>& fresh) const {
        std::vector<uint32_t> kept;
        for (uint32_t j : fresh)
            if (j < system_.candidates() && !in_work_[j]) kept.push_back(j);
        return kept;
    }

    // Extends the working-set Gram by the new columns: one GEMM per channel (the new columns
    // against every member), appended to the factored problem, which is then solved. The
    // members' sqrt(w)-scaled columns are kept per channel between passes (scaled_[c], column a
    // = member a), so only the new ones are gathered; the product reads the same values in the
    // same ns x new_n column-major layout as a freshly gathered matrix, so the same bits.
    void extend(const std::vector<uint32_t>& fresh) {
        const size_t ns = system_.sensors();
        const size_t old_n = work_.size(), add_n = fresh.size(), new_n = old_n + add_n;
        for (uint32_t j : fresh) {
            in_work_[j] = 1;
            work_.push_back(j);
        }
        if (new_n > scaled_cap_) {
            const size_t cap = std::max(new_n, 2 * scaled_cap_);
            for (int c = 0; c < channels_; ++c) {
                std::vector<double> grown(ns * cap);
                std::copy(scaled_[c].begin(), scaled_[c].begin() + static_cast<std::ptrdiff_t>(ns * old_n), grown.begin());
                scaled_[c].swap(grown);
            }
            scaled_cap_ = cap;
        }
        for (size_t a = old_n; a < new_n; ++a) {
            const float* col = system_.column(work_[a]);
            for (int c = 0; c < channels_; ++c) {
                double* out = scaled_[c].data() + a * ns;
                for (size_t i = 0; i < ns; ++i) out[i] = double(sqrt_w_[i]) * col[3 * i + size_t(c)];
            }
        }
        std::vector<double> g(new_n);
        for (int c = 0; c < channels_; ++c) {
            const Eigen::Map<const Eigen::MatrixXd> all(scaled_[c].data(), Eigen::Index(ns), Eigen::Index(new_n));
            Eigen::MatrixXd block = all.transpose() * all.rightCols(Eigen::Index(add_n));
            for (size_t a = 0; a < add_n; ++a) {
                for (size_t m = 0; m < old_n + a; ++m) g[m] = block(Eigen::Index(m), Eigen::Index(a));
                sub_[size_t(c)].append(g.data(), block(Eigen::Index(old_n + a), Eigen::Index(a)),
                                       system_.b(work_[old_n + a])[size_t(c)]);
            }
            sub_[size_t(c)].solve();
        }
    }

    // Members at zero in every channel leave the working set (they re-enter if their gradient
    // turns positive), so the problem stays the size of the support, not of everything ever
    // tried. (Each removal moves the last member into the hole.)
    void drop_zeros() {
        for (size_t a = work_.size(); a-- > 0;) {
            bool zero = true;
            for (int c = 0; c < channels_; ++c) zero &= !(sub_[size_t(c)].x(a) > 0);
            if (!zero) continue;
            in_work_[work_[a]] = 0;
            for (auto& s : sub_) s.remove(a);
            const size_t last = work_.size() - 1, ns = system_.sensors();
            if (a != last)
                for (int c = 0; c < channels_; ++c)
                    std::copy(scaled_[c].begin() + static_cast<std::ptrdiff_t>(last * ns),
                              scaled_[c].begin() + static_cast<std::ptrdiff_t>((last + 1) * ns),
                              scaled_[c].begin() + static_cast<std::ptrdiff_t>(a * ns));
            work_[a] = work_.back();
            work_.pop_back();
        }
    }

    // Residual and gradient over all candidates outside the working set (the only ones
    // violators() reads; a member's entry is refreshed should it leave): one pass over the matrix.
    void update_gradient() {
        const size_t n3 = system_.n3();
        std::vector<double> r(system_.target().begin(), system_.target().end());
        for (size_t a = 0; a < work_.size(); ++a) {
            const double xa[3] = {x(a, 0), x(a, 1), x(a, 2)};
            system_.subtract_column(work_[a], xa, r.data());
        }
        std::vector<float> wr(n3);
        for (size_t e = 0; e < n3; ++e) wr[e] = float(system_.weights3()[e] * r[e]);
        system_.project_all(wr.data(), grad_, &in_work_);
    }

    // The members with a positive factor, in candidate order (so callers see the same solution
    // whatever the working-set history).
    SparseSolution solution() const {
        SparseSolution out;
        for (size_t a = 0; a < work_.size(); ++a) {
            const double x0 = x(a, 0), x1 = x(a, 1), x2 = x(a, 2);
            if (x0 > 0 || x1 > 0 || x2 > 0) {
                out.index.push_back(work_[a]);
                out.a.push_back({x0, x1, x2});
            }
        }
        std::vector<size_t> order(out.index.size());
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](size_t p, size_t q) { return out.index[p] < out.index[q]; });
        SparseSolution sorted;
        for (size_t p : order) {
            sorted.index.push_back(out.index[p]);
            sorted.a.push_back(out.a[p]);
        }
        return sorted;
    }

private:
    const LeastSquaresSystem& system_;
    const NnlsAllOptions& options_;
    int channels_;
    Rgb3 ynorm_{};
    std::vector<uint32_t> work_;  // the working set
    std::vector<char> in_work_;
    std::vector<IncrementalNnls> sub_;  // kept factored from one outer pass to the next
    std::vector<float> grad_;
    std::vector<float> sqrt_w_;
    std::vector<double> scaled_[3];  // per channel: ns x scaled_cap_, column a = sqrt(w) .* member a
    size_t scaled_cap_ = 0;
};

}  // namespace

SparseSolution nnls_all(const LeastSquaresSystem& system, const NnlsAllOptions& options,
                        NnlsReport* report_out, const Progress& progress) {
    WorkingSetNnls ws(system, options);
    NnlsReport report;
    std::vector<uint32_t> fresh(options.warm.begin(), options.warm.end());
    for (size_t outer = 0; outer < options.max_outer; ++outer) {
        if (outer > 0 || fresh.empty()) fresh = ws.violators();
        fresh = ws.new_ones(fresh);
        if (fresh.empty()) {
            report.converged = true;
            break;
        }
        ++report.iterations;
        ws.extend(fresh);
        ws.drop_zeros();
        ws.update_gradient();
        progress.report("nnls", std::min(0.95, 0.05 + 0.9 * double(outer + 1) / 30.0));
    }
    if (report_out) *report_out = report;
    return ws.solution();
}

}  // namespace ilp::solver
