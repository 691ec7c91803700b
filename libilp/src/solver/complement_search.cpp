#include "solver/complement_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Dense>

#include "solver/kernels.hpp"
#include "parallel/parallel_for.hpp"
#include "random/random.hpp"

namespace ilp::solver {

namespace {

using Clock = std::chrono::steady_clock;
using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;

// Fixed chunking for the basis sums, so the float summation order (and the basis) does not
// depend on the thread count.
constexpr size_t kChunks = 16;
constexpr size_t kBlock = 256;

}  // namespace

ComplementSearch::ComplementSearch(const LeastSquaresSystem& system, const ComplementSearchOptions& options,
                                   const Progress& progress)
    : system_(&system), options_(options) {
    auto start = Clock::now();
    const size_t nl = system.candidates(), n3 = system.n3();
    inv_norm_.resize(3 * nl);
    for (size_t j = 0; j < nl; ++j)
        for (int c = 0; c < 3; ++c) {
            double n = system.norm(j)[c];
            inv_norm_[3 * j + c] = n > 0 ? float(1.0 / n) : 0.0f;
        }
    const size_t d = std::min({options.prefilter_dims, n3, nl});
    if (d == 0) return;
    dims_ = d;
    const unsigned threads = parallel::resolve_threads(options.threads);
    std::vector<float> sw(n3);
    for (size_t e = 0; e < n3; ++e) sw[e] = std::sqrt(system.weights3()[e]);
    // v_j = W^1/2 c_j, each channel scaled to unit norm: then v_j . u = sum_c cos(c_jc, r+_c).
    auto gather = [&](size_t j0, size_t j1, MatF& v) {
        v.resize(Eigen::Index(n3), Eigen::Index(j1 - j0));
        for (size_t j = j0; j < j1; ++j) {
            const float* col = system.column(j);
            for (size_t e = 0; e < n3; ++e) v(Eigen::Index(e), Eigen::Index(j - j0)) = col[e] * sw[e] * inv_norm_[3 * j + e % 3];
        }
    };
    // The basis is found from a sample of the columns (every stride-th: neighbouring grid cells
    // are nearly parallel, so the sample spans almost the same space at a fraction of the cost);
    // only the final projection touches every column.
    const size_t stride = nl >= 8 * d ? 4 : 1;
    const size_t ns_cols = (nl + stride - 1) / stride;
    auto gather_sample = [&](size_t s0, size_t s1, MatF& v) {
        v.resize(Eigen::Index(n3), Eigen::Index(s1 - s0));
        for (size_t s = s0; s < s1; ++s) {
            const size_t j = s * stride;
            const float* col = system.column(j);
            for (size_t e = 0; e < n3; ++e) v(Eigen::Index(e), Eigen::Index(s - s0)) = col[e] * sw[e] * inv_norm_[3 * j + e % 3];
        }
    };
    // Y = V_sample * Z summed over column blocks, chunk by chunk in a fixed order.
    auto multiply = [&](const MatF& z /* sample x d */) {
        std::vector<MatF> part(kChunks, MatF::Zero(Eigen::Index(n3), Eigen::Index(d)));
        parallel::parallel_partition(kChunks, threads, [&](size_t c0, size_t c1, unsigned w) {
            MatF v;
            for (size_t ch = c0; ch < c1; ++ch) {
                if (w == 0) progress.report("tree", 0.0);
                const size_t j0 = ns_cols * ch / kChunks, j1 = ns_cols * (ch + 1) / kChunks;
                for (size_t b = j0; b < j1; b += kBlock) {
                    const size_t e = std::min(j1, b + kBlock);
                    gather_sample(b, e, v);
                    part[ch].noalias() += v * z.middleRows(Eigen::Index(b), Eigen::Index(e - b));
                }
            }
        });
        MatF y = part[0];
        for (size_t ch = 1; ch < kChunks; ++ch) y += part[ch];
        return y;
    };
    auto transpose_multiply = [&](const MatF& q /* n3 x d */, bool sample) {
        const size_t n = sample ? ns_cols : nl;
        MatF z{Eigen::Index(n), Eigen::Index(d)};
        parallel::parallel_partition((n + kBlock - 1) / kBlock, threads, [&](size_t b0, size_t b1, unsigned) {
            MatF v;
            for (size_t b = b0; b < b1; ++b) {
                if (b == b0 || (b - b0) % 8 == 0) progress.check();
                const size_t j0 = b * kBlock, j1 = std::min(n, j0 + kBlock);
                if (sample) gather_sample(j0, j1, v); else gather(j0, j1, v);
                z.middleRows(Eigen::Index(j0), Eigen::Index(j1 - j0)).noalias() = v.transpose() * q;
            }
        });
        return z;
    };
    auto orthonormal = [&](const MatF& y) {
        Eigen::MatrixXd yd = y.cast<double>();
        Eigen::HouseholderQR<Eigen::MatrixXd> qr(yd);
        Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(yd.rows(), yd.cols());
        return MatF(q.cast<float>());
    };
    random::Random rng(0x5EEDC0DEull);
    MatF omega{Eigen::Index(ns_cols), Eigen::Index(d)};
    for (Eigen::Index i = 0; i < omega.rows(); ++i)
        for (Eigen::Index k = 0; k < omega.cols(); ++k) omega(i, k) = (rng.next() >> 63) ? 1.0f : -1.0f;
    MatF q = orthonormal(multiply(omega));
    q = orthonormal(multiply(transpose_multiply(q, true)));  // one power iteration
    MatF p = transpose_multiply(q, false);                   // N_L x d
    basis_.assign(q.data(), q.data() + q.size());
    std::vector<float> projected(d * nl);
    for (size_t j = 0; j < nl; ++j)
        for (size_t k = 0; k < d; ++k) projected[j * d + k] = p(Eigen::Index(j), Eigen::Index(k));
    prefilter_ = PrefilterBlocks(projected, d);
    build_seconds_ = std::chrono::duration<double>(Clock::now() - start).count();
}

std::vector<float> ComplementSearch::query_vector(const std::vector<float>& residual) const {
    const LeastSquaresSystem& sys = *system_;
    const size_t n3 = sys.n3();
    const std::vector<float>& w3 = sys.weights3();
    // W r+, scaled per channel to unit weighted norm.
    auto build = [&](const std::vector<float>& r, std::vector<float>& u) {
        double norm2[3] = {0, 0, 0};
        u.resize(n3);
        for (size_t e = 0; e < n3; ++e) {
            float v = std::max(0.0f, r[e]);
            u[e] = w3[e] * v;
            norm2[e % 3] += double(w3[e]) * v * v;
        }
        float inv[3];
        for (int c = 0; c < 3; ++c) inv[c] = norm2[c] > 0 ? float(1.0 / std::sqrt(norm2[c])) : 0.0f;
        for (size_t e = 0; e < n3; ++e) u[e] *= inv[e % 3];
        return norm2[0] + norm2[1] + norm2[2] > 0;
    };
    std::vector<float> u;
    if (!build(residual, u)) build(sys.target(), u);
    return u;
}

float ComplementSearch::exact_score(uint32_t j, const float* u) const {
    double d[3];
    system_->dot3f_column(j, u, d);
    return float(d[0]) * inv_norm_[3 * j] + float(d[1]) * inv_norm_[3 * j + 1] + float(d[2]) * inv_norm_[3 * j + 2];
}

std::vector<uint32_t> ComplementSearch::query_exact(const std::vector<float>& residual, size_t m,
                                                    const std::vector<uint32_t>& exclude) const {
    const size_t nl = system_->candidates();
    std::vector<float> u = query_vector(residual);
    system_->project_all(u.data(), dots_);
    std::vector<std::pair<float, uint32_t>> scored;
    scored.reserve(nl);
    size_t ex = 0;
    for (size_t j = 0; j < nl; ++j) {
        while (ex < exclude.size() && exclude[ex] < j) ++ex;
        if (ex < exclude.size() && exclude[ex] == j) continue;
        float s = float(dots_[3 * j]) * inv_norm_[3 * j] + float(dots_[3 * j + 1]) * inv_norm_[3 * j + 1] +
                  float(dots_[3 * j + 2]) * inv_norm_[3 * j + 2];
        scored.emplace_back(s, uint32_t(j));
    }
    m = std::min(m, scored.size());
    std::partial_sort(scored.begin(), scored.begin() + std::ptrdiff_t(m), scored.end(), ranks_before);
    std::vector<uint32_t> out(m);
    for (size_t k = 0; k < m; ++k) out[k] = scored[k].second;
    return out;
}

std::vector<float> ComplementSearch::query_coordinates(const std::vector<float>& u) const {
    const size_t n3 = system_->n3(), d = dims_;
    std::vector<float> q(d, 0.0f);
    for (size_t k = 0; k < d; ++k) {
        const float* b = &basis_[k * n3];
        float acc[8] = {};
        size_t e = 0;
        for (; e + 8 <= n3; e += 8)
            for (int t = 0; t < 8; ++t) acc[t] += b[e + t] * u[e + t];
        double s = 0;
        for (int t = 0; t < 8; ++t) s += acc[t];
        for (; e < n3; ++e) s += double(b[e]) * u[e];
        q[k] = float(s);
    }
    return q;
}

std::vector<ScoredCandidate> ComplementSearch::prefilter_top(const std::vector<float>& u, size_t want,
                                                             const std::vector<uint32_t>& exclude, size_t& pool) const {
    const std::vector<float> q = query_coordinates(u);
    return prefilter_.top(q.data(), want, exclude, pool, options_.prune, parallel::resolve_threads(options_.threads));
}

std::vector<uint32_t> ComplementSearch::rerank(std::vector<std::pair<float, uint32_t>> ranked, size_t m,
                                               const float* u) const {
    for (auto& s : ranked) s.first = exact_score(s.second, u);
    m = std::min(m, ranked.size());
    std::partial_sort(ranked.begin(), ranked.begin() + std::ptrdiff_t(m), ranked.end(), ranks_before);
    std::vector<uint32_t> out;
    for (size_t k = 0; k < m; ++k) out.push_back(ranked[k].second);
    return out;
}

std::vector<uint32_t> ComplementSearch::query(const std::vector<float>& residual, size_t m,
                                              const std::vector<uint32_t>& exclude) const {
    auto start = Clock::now();
    std::vector<uint32_t> out;
    if (dims_ == 0) {
        out = query_exact(residual, m, exclude);
    } else {
        std::vector<float> u = query_vector(residual);
        size_t pool = 0;
        out = rerank(prefilter_top(u, std::max(options_.rerank, m), exclude, pool), m, u.data());
    }
    ++queries_;
    seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
    return out;
}

ComplementShortlist ComplementSearch::shortlist(const std::vector<float>& residual, size_t m,
                                                const std::vector<uint32_t>& exclude) const {
    auto start = Clock::now();
    ComplementShortlist s;
    s.m = m;
    if (dims_ == 0) {
        s.exclude = exclude;
        return s;
    }
    s.top = prefilter_top(query_vector(residual), std::max(options_.rerank, m) + 1, exclude, s.pool);
    std::sort(s.top.begin(), s.top.end(), ranks_before);
    seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
    return s;
}

std::vector<uint32_t> ComplementSearch::query(const ComplementShortlist& s, const std::vector<float>& residual,
                                              uint32_t extra) const {
    if (dims_ == 0) {
        std::vector<uint32_t> exclude = s.exclude;
        exclude.insert(std::upper_bound(exclude.begin(), exclude.end(), extra), extra);
        exclude.erase(std::unique(exclude.begin(), exclude.end()), exclude.end());
        return query(residual, s.m, exclude);
    }
    auto start = Clock::now();
    // `extra` is in the pool unless the shortlist's exclusion list already had it.
    std::vector<std::pair<float, uint32_t>> ranked;
    ranked.reserve(s.top.size());
    bool dropped = false;
    for (const auto& c : s.top) {
        if (c.second == extra) {
            dropped = true;
            continue;
        }
        ranked.push_back(c);
    }
    // Whether extra was in the pool, where the shortlist does not hold it: below the top r + 1,
    // so it was not excluded before (the caller excludes a candidate it did not exclude then).
    const size_t pool = s.pool - (dropped || s.top.size() < s.pool ? 1 : 0);
    const size_t r = std::min(pool, std::max(options_.rerank, s.m));
    ranked.resize(std::min(r, ranked.size()));
    const std::vector<float> u = query_vector(residual);
    std::vector<uint32_t> out = rerank(std::move(ranked), s.m, u.data());
    ++queries_;
    seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
    return out;
}

}  // namespace ilp::solver
