#include "solver/nnls.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Dense>

#include "solver/parallel.hpp"

namespace ilp::solver {

namespace {

// Lower-triangular L with L L^T = G restricted to the passive set, kept in the order the
// variables entered. Row-major with a fixed stride so rows can be appended and deleted in place.
class ActiveCholesky {
public:
    explicit ActiveCholesky(size_t capacity) : cap_(std::max<size_t>(capacity, 1)), l_(cap_ * cap_) {}

    size_t size() const { return members_.size(); }
    size_t member(size_t r) const { return members_[r]; }

    // Appends variable j. Returns false (and changes nothing) when its column is numerically
    // dependent on the passive set: LH would then cycle on rounding noise.
    bool add(size_t j, const double* G, size_t n) {
        const size_t k = members_.size();
        double* row = &l_[k * cap_];
        double s = G[j * n + j];
        const double gjj = s;
        for (size_t r = 0; r < k; ++r) {
            double v = G[j * n + members_[r]];
            const double* lr = &l_[r * cap_];
            for (size_t c = 0; c < r; ++c) v -= lr[c] * row[c];
            v /= lr[r];
            row[r] = v;
            s -= v * v;
        }
        if (!(s > 1e-11 * gjj) || !(gjj > 0)) return false;
        row[k] = std::sqrt(s);
        members_.push_back(j);
        return true;
    }

    // Deletes the variable at position pos; Givens rotations on neighbouring columns restore
    // the triangular shape (O(p^2)).
    void remove(size_t pos) {
        const size_t k = members_.size();
        for (size_t r = pos; r + 1 < k; ++r)
            std::copy(&l_[(r + 1) * cap_], &l_[(r + 1) * cap_] + r + 2, &l_[r * cap_]);
        for (size_t r = pos; r + 1 < k; ++r) {
            double a = l_[r * cap_ + r], b = l_[r * cap_ + r + 1];
            double h = std::hypot(a, b);
            double c = a / h, s = b / h;
            for (size_t rr = r; rr + 1 < k; ++rr) {
                double& x = l_[rr * cap_ + r];
                double& y = l_[rr * cap_ + r + 1];
                double nx = c * x + s * y, ny = -s * x + c * y;
                x = nx;
                y = ny;
            }
            l_[r * cap_ + r + 1] = 0;
        }
        members_.erase(members_.begin() + static_cast<std::ptrdiff_t>(pos));
    }

    // z = G_PP^{-1} rhs (both in member order).
    void solve(const std::vector<double>& rhs, std::vector<double>& z) const {
        const size_t k = members_.size();
        z.assign(rhs.begin(), rhs.begin() + static_cast<std::ptrdiff_t>(k));
        for (size_t r = 0; r < k; ++r) {
            const double* lr = &l_[r * cap_];
            double v = z[r];
            for (size_t c = 0; c < r; ++c) v -= lr[c] * z[c];
            z[r] = v / lr[r];
        }
        for (size_t r = k; r-- > 0;) {
            double v = z[r];
            for (size_t c = r + 1; c < k; ++c) v -= l_[c * cap_ + r] * z[c];
            z[r] = v / l_[r * cap_ + r];
        }
    }

private:
    size_t cap_;
    std::vector<double> l_;
    std::vector<size_t> members_;
};

}  // namespace

NnlsReport nnls_gram(const double* G, const double* b, size_t n, double* x, double tolerance,
                     double scale) {
    NnlsReport report;
    for (size_t j = 0; j < n; ++j)
        if (!(x[j] > 0) || !(G[j * n + j] > 0)) x[j] = 0;
    ActiveCholesky chol(n);
    std::vector<char> passive(n, 0), blocked(n, 0);
    for (size_t j = 0; j < n; ++j)
        if (x[j] > 0) {
            if (chol.add(j, G, n))
                passive[j] = 1;
            else
                x[j] = 0;
        }

    std::vector<double> rhs, z;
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

    if (chol.size() > 0) {
        solve_passive();
        make_feasible();
    }
    std::vector<double> w(n);
    const size_t max_iterations = 3 * n + 30;
    for (size_t iter = 0; iter < max_iterations; ++iter) {
        size_t best = n;
        double best_score = 0;
        for (size_t j = 0; j < n; ++j) {
            if (passive[j] || blocked[j]) continue;
            double gjj = G[j * n + j];
            if (!(gjj > 0)) continue;
            double wj = b[j];
            for (size_t r = 0; r < chol.size(); ++r) wj -= G[j * n + chol.member(r)] * x[chol.member(r)];
            double sj = std::sqrt(gjj);
            if (wj <= tolerance * sj * scale) continue;
            double score = wj / sj;
            if (score > best_score) {
                best_score = score;
                best = j;
            }
        }
        if (best == n) {
            report.converged = true;
            break;
        }
        ++report.iterations;
        if (!chol.add(best, G, n)) {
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
    return report;
}

SparseSolution nnls_all(const LeastSquaresSystem& system, const NnlsAllOptions& options,
                        NnlsReport* report_out, const Progress& progress) {
    const size_t nl = system.candidates(), ns = system.sensors(), n3 = system.n3();
    Rgb3 ynorm;
    for (int c = 0; c < 3; ++c) ynorm[c] = std::sqrt(system.yy()[c]);

    std::vector<uint32_t> work;            // the working set
    std::vector<char> in_work(nl, 0);
    Eigen::MatrixXd gram[3];               // Gram of the working set, per channel
    std::vector<double> x[3];
    std::vector<float> grad(3 * nl);
    for (size_t j = 0; j < nl; ++j)
        for (int c = 0; c < 3; ++c) grad[3 * j + c] = float(system.b(j)[c]);

    std::vector<float> sqrt_w(ns);
    for (size_t i = 0; i < ns; ++i) sqrt_w[i] = std::sqrt(system.weights3()[3 * i]);

    NnlsReport report;
    std::vector<uint32_t> fresh(options.warm.begin(), options.warm.end());
    for (size_t outer = 0; outer < options.max_outer; ++outer) {
        // Candidates violating KKT, ranked per channel by their normalised gradient (the cosine
        // between column and residual); the best few of each channel join the working set.
        if (outer > 0 || fresh.empty()) {
            fresh.clear();
            const size_t per_channel = 16 + work.size() / 4;
            for (int c = 0; c < 3; ++c) {
                std::vector<std::pair<float, uint32_t>> violators;
                for (size_t j = 0; j < nl; ++j) {
                    if (in_work[j]) continue;
                    double nj = system.norm(j)[c];
                    if (!(nj > 0)) continue;
                    double g = grad[3 * j + c];
                    if (g > options.tolerance * nj * ynorm[c])
                        violators.emplace_back(float(g / nj), uint32_t(j));
                }
                auto better = [](const std::pair<float, uint32_t>& a, const std::pair<float, uint32_t>& b) {
                    return a.first > b.first || (a.first == b.first && a.second < b.second);
                };
                if (violators.size() > per_channel) {
                    std::nth_element(violators.begin(), violators.begin() + static_cast<std::ptrdiff_t>(per_channel),
                                     violators.end(), better);
                    violators.resize(per_channel);
                }
                for (auto& v : violators) fresh.push_back(v.second);
            }
            std::sort(fresh.begin(), fresh.end());
            fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
        }
        {
            std::vector<uint32_t> kept;
            for (uint32_t j : fresh)
                if (j < nl && !in_work[j]) kept.push_back(j);
            fresh.swap(kept);
        }
        if (fresh.empty()) {
            report.converged = true;
            break;
        }
        ++report.iterations;

        // Extend the working-set Gram by the new columns: one GEMM per channel.
        const size_t old_n = work.size(), add_n = fresh.size(), new_n = old_n + add_n;
        for (uint32_t j : fresh) {
            in_work[j] = 1;
            work.push_back(j);
        }
        Eigen::MatrixXd all(ns, new_n);
        for (int c = 0; c < 3; ++c) {
            for (size_t a = 0; a < new_n; ++a) {
                const float* col = system.column(work[a]);
                for (size_t i = 0; i < ns; ++i) all(i, a) = double(sqrt_w[i]) * col[3 * i + c];
            }
            Eigen::MatrixXd block = all.transpose() * all.rightCols(add_n);
            gram[c].conservativeResize(new_n, new_n);
            gram[c].rightCols(add_n) = block;
            gram[c].bottomLeftCorner(add_n, old_n) = block.topRows(old_n).transpose();
            x[c].resize(new_n, 0.0);
            std::vector<double> bc(new_n);
            for (size_t a = 0; a < new_n; ++a) bc[a] = system.b(work[a])[c];
            nnls_gram(gram[c].data(), bc.data(), new_n, x[c].data(), 1e-10, ynorm[c]);
        }

        // Members at zero in every channel leave the working set (they re-enter if their
        // gradient turns positive), so the Gram matrix stays the size of the support, not of
        // everything ever tried.
        {
            std::vector<size_t> keep;
            for (size_t a = 0; a < new_n; ++a)
                if (x[0][a] > 0 || x[1][a] > 0 || x[2][a] > 0) keep.push_back(a);
                else in_work[work[a]] = 0;
            if (keep.size() < new_n) {
                const size_t kn = keep.size();
                std::vector<uint32_t> kw(kn);
                for (size_t p = 0; p < kn; ++p) kw[p] = work[keep[p]];
                work.swap(kw);
                for (int c = 0; c < 3; ++c) {
                    Eigen::MatrixXd g(kn, kn);
                    for (size_t q = 0; q < kn; ++q)
                        for (size_t p = 0; p < kn; ++p) g(p, q) = gram[c](keep[p], keep[q]);
                    gram[c].swap(g);
                    std::vector<double> xc(kn);
                    for (size_t p = 0; p < kn; ++p) xc[p] = x[c][keep[p]];
                    x[c].swap(xc);
                }
            }
        }
        const size_t wn = work.size();

        // Residual and gradient over all candidates: one pass over the matrix.
        std::vector<double> r(system.target().begin(), system.target().end());
        for (size_t a = 0; a < wn; ++a) {
            const float* col = system.column(work[a]);
            for (size_t e = 0; e < n3; e += 3)
                for (int c = 0; c < 3; ++c) r[e + c] -= x[c][a] * col[e + c];
        }
        std::vector<float> wr(n3);
        for (size_t e = 0; e < n3; ++e) wr[e] = float(system.weights3()[e] * r[e]);
        system.project_all(wr.data(), grad);
        progress.report("nnls", std::min(0.95, 0.05 + 0.9 * double(outer + 1) / 30.0));
    }

    SparseSolution out;
    for (size_t a = 0; a < work.size(); ++a) {
        if (x[0][a] > 0 || x[1][a] > 0 || x[2][a] > 0) {
            out.index.push_back(work[a]);
            out.a.push_back({x[0][a], x[1][a], x[2][a]});
        }
    }
    // Candidate order, so callers see the same solution whatever the working-set history.
    std::vector<size_t> order(out.index.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t p, size_t q) { return out.index[p] < out.index[q]; });
    SparseSolution sorted;
    for (size_t p : order) {
        sorted.index.push_back(out.index[p]);
        sorted.a.push_back(out.a[p]);
    }
    if (report_out) *report_out = report;
    return sorted;
}

}  // namespace ilp::solver
