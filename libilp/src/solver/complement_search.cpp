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

// Fixed chunking for the basis sums, so the float summation order (and the basis) does not
// depend on the thread count.
constexpr size_t kChunks = 16;
constexpr size_t kBlock = 256;

// The nonzero entries (interleaved entry index, value) of consecutive columns, column c's from
// start[c] to start[c + 1].
struct SparseColumns {
    std::vector<uint32_t> index;
    std::vector<float> value;
    std::vector<size_t> start{0};

    void clear() {
        index.clear();
        value.clear();
        start.assign(1, 0);
    }
};

// A d-column matrix of n rows stored as panels of kPanel columns (the last one padded with
// zeros): panel g holds rows 0 .. n - 1 of columns kPanel g .. kPanel g + kPanel - 1, row by
// row. A product streams one panel at a time, which stays in cache (n3 = 1,500: 192 KB).
constexpr size_t kPanel = 32;

struct Panels {
    size_t rows = 0, count = 0;
    std::vector<float> data;

    Panels(size_t n, size_t d) : rows(n), count((d + kPanel - 1) / kPanel), data(count * n * kPanel, 0.0f) {}
    float* panel(size_t g) { return data.data() + g * rows * kPanel; }
    const float* panel(size_t g) const { return data.data() + g * rows * kPanel; }
    float& at(size_t i, size_t k) { return data[(k / kPanel) * rows * kPanel + i * kPanel + k % kPanel]; }
    float at(size_t i, size_t k) const { return data[(k / kPanel) * rows * kPanel + i * kPanel + k % kPanel]; }
};

// The first d columns of p (rows x d) as a double matrix, and back.
Eigen::MatrixXd to_matrix(const Panels& p, size_t d) {
    Eigen::MatrixXd m{Eigen::Index(p.rows), Eigen::Index(d)};
    for (size_t k = 0; k < d; ++k)
        for (size_t i = 0; i < p.rows; ++i) m(Eigen::Index(i), Eigen::Index(k)) = double(p.at(i, k));
    return m;
}
void from_matrix(const Eigen::MatrixXd& m, Panels& p) {
    for (Eigen::Index k = 0; k < m.cols(); ++k)
        for (Eigen::Index i = 0; i < m.rows(); ++i) p.at(size_t(i), size_t(k)) = float(m(i, k));
}

// out[0, kPanel) = sum_t value[t] * panel[index[t] * kPanel + (0, kPanel)], t in [t0, t1): eight
// partial sums in registers.
inline void gather_panel(const SparseColumns& v, size_t t0, size_t t1, const float* panel, float* out) {
    Float4 a0{}, a1{}, a2{}, a3{}, a4{}, a5{}, a6{}, a7{};
    for (size_t t = t0; t < t1; ++t) {
        const float s = v.value[t];
        const Float4 x{s, s, s, s};
        const float* r = panel + size_t(v.index[t]) * kPanel;
        a0 += x * load4(r);
        a1 += x * load4(r + 4);
        a2 += x * load4(r + 8);
        a3 += x * load4(r + 12);
        a4 += x * load4(r + 16);
        a5 += x * load4(r + 20);
        a6 += x * load4(r + 24);
        a7 += x * load4(r + 28);
    }
    store4(out, a0);
    store4(out + 4, a1);
    store4(out + 8, a2);
    store4(out + 12, a3);
    store4(out + 16, a4);
    store4(out + 20, a5);
    store4(out + 24, a6);
    store4(out + 28, a7);
}

// panel[index[t] * kPanel + (0, kPanel)] += value[t] * z[0, kPanel), t in [t0, t1).
inline void scatter_panel(const SparseColumns& v, size_t t0, size_t t1, const float* z, float* panel) {
    const Float4 z0 = load4(z), z1 = load4(z + 4), z2 = load4(z + 8), z3 = load4(z + 12), z4 = load4(z + 16),
                 z5 = load4(z + 20), z6 = load4(z + 24), z7 = load4(z + 28);
    for (size_t t = t0; t < t1; ++t) {
        const float s = v.value[t];
        const Float4 x{s, s, s, s};
        float* r = panel + size_t(v.index[t]) * kPanel;
        store4(r, load4(r) + x * z0);
        store4(r + 4, load4(r + 4) + x * z1);
        store4(r + 8, load4(r + 8) + x * z2);
        store4(r + 12, load4(r + 12) + x * z3);
        store4(r + 16, load4(r + 16) + x * z4);
        store4(r + 20, load4(r + 20) + x * z5);
        store4(r + 24, load4(r + 24) + x * z6);
        store4(r + 28, load4(r + 28) + x * z7);
    }
}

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
    // Only v_j's nonzero entries take part in the products below (most columns are zero over
    // most sensors: shadows, other rooms), so they cost in proportion to the nonzeros.
    auto append_entries = [&](size_t j, SparseColumns& v) {
        const float* col = system.column(j);
        size_t n = v.index.size();
        auto take = [&](size_t e0, size_t e1) {
            v.index.resize(n + (e1 - e0));
            v.value.resize(n + (e1 - e0));
            for (size_t e = e0; e < e1; ++e) {
                const float x = col[e] * sw[e] * inv_norm_[3 * j + e % 3];
                v.index[n] = uint32_t(e);
                v.value[n] = x;
                n += x != 0;
            }
        };
        size_t n_runs = 0;
        const BlockRun* runs = system.column_runs(j, n_runs);
        for (size_t r = 0; r < n_runs; ++r) take(24 * size_t(runs[r].begin), 24 * size_t(runs[r].end));
        take(n3 / 24 * 24, n3);
        v.index.resize(n);
        v.value.resize(n);
        v.start.push_back(n);
    };
    // The basis is found from a sample of the columns (every stride-th: neighbouring grid cells
    // are nearly parallel, so the sample spans almost the same space at a fraction of the cost);
    // only the final projection touches every column.
    const size_t stride = nl >= 8 * d ? 4 : 1;
    const size_t ns_cols = (nl + stride - 1) / stride;
    // Y = V_sample Z (z: sample x d, y: n3 x d), summed chunk by chunk in a fixed order.
    auto multiply = [&](const Panels& z) {
        std::vector<Panels> part(kChunks, Panels(0, 0));
        parallel::parallel_partition(kChunks, threads, [&](size_t c0, size_t c1, unsigned w) {
            SparseColumns v;
            float zrow[kPanel];
            for (size_t ch = c0; ch < c1; ++ch) {
                if (w == 0) progress.report("tree", 0.0);
                progress.check();
                part[ch] = Panels(n3, d);
                const size_t s0 = ns_cols * ch / kChunks, s1 = ns_cols * (ch + 1) / kChunks;
                v.clear();
                for (size_t s = s0; s < s1; ++s) append_entries(s * stride, v);
                for (size_t g = 0; g < z.count; ++g)
                    for (size_t s = s0; s < s1; ++s) {
                        std::copy_n(z.panel(g) + s * kPanel, kPanel, zrow);
                        scatter_panel(v, v.start[s - s0], v.start[s - s0 + 1], zrow, part[ch].panel(g));
                    }
            }
        });
        Panels y = std::move(part[0]);
        for (size_t ch = 1; ch < kChunks; ++ch)
            for (size_t i = 0; i < y.data.size(); ++i) y.data[i] += part[ch].data[i];
        return y;
    };
    // Z = V^T Q (q: n3 x d, z: columns x d) over every every-th column.
    auto transpose_multiply = [&](const Panels& q, size_t every) {
        const size_t n = (nl + every - 1) / every;
        Panels z(n, d);
        parallel::parallel_partition((n + kBlock - 1) / kBlock, threads, [&](size_t b0, size_t b1, unsigned) {
            SparseColumns v;
            for (size_t b = b0; b < b1; ++b) {
                if (b == b0 || (b - b0) % 8 == 0) progress.check();
                const size_t j0 = b * kBlock, j1 = std::min(n, j0 + kBlock);
                v.clear();
                for (size_t j = j0; j < j1; ++j) append_entries(j * every, v);
                for (size_t g = 0; g < q.count; ++g)
                    for (size_t j = j0; j < j1; ++j)
                        gather_panel(v, v.start[j - j0], v.start[j - j0 + 1], q.panel(g), z.panel(g) + j * kPanel);
            }
        });
        return z;
    };
    // An orthonormal basis of the columns of y (n3 x d).
    auto orthonormal = [&](const Panels& y) {
        const Eigen::MatrixXd yd = to_matrix(y, d);
        Eigen::HouseholderQR<Eigen::MatrixXd> qr(yd);
        Panels q(n3, d);
        from_matrix(qr.householderQ() * Eigen::MatrixXd::Identity(yd.rows(), yd.cols()), q);
        return q;
    };
    random::Random rng(0x5EEDC0DEull);
    Panels omega(ns_cols, d);
    for (size_t s = 0; s < ns_cols; ++s)
        for (size_t k = 0; k < d; ++k) omega.at(s, k) = (rng.next() >> 63) ? 1.0f : -1.0f;
    Panels q = orthonormal(multiply(omega));
    q = orthonormal(multiply(transpose_multiply(q, stride)));  // one power iteration
    // The basis turned to the sample's principal axes (largest energy first): the same span and
    // scores, but the blocks' median splits (widest coordinate first) then follow the directions
    // in which the candidates differ most, which keeps the blocks tight.
    {
        // A quarter of the sample is enough for the axes.
        const Eigen::MatrixXf zf = to_matrix(transpose_multiply(q, 4 * stride), d).cast<float>();
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig((zf.transpose() * zf).cast<double>());
        from_matrix(to_matrix(q, d) * eig.eigenvectors().rowwise().reverse(), q);
    }
    const Panels p = transpose_multiply(q, 1);               // N_L x d
    // A query vector is u = W r+ (scaled), and v_j . W^-1/2 u is the cosine score: the basis is
    // kept as W^-1/2 Q, so that its coordinates of u are those of W^1/2 r+ (query_coordinates).
    basis_.resize(n3 * d);
    for (size_t k = 0; k < d; ++k)
        for (size_t e = 0; e < n3; ++e) basis_[k * n3 + e] = sw[e] > 0 ? q.at(e, k) / sw[e] : 0.0f;
    std::vector<float> projected(nl * d);
    for (size_t j = 0; j < nl; ++j)
        for (size_t k = 0; k < d; ++k) projected[j * d + k] = p.at(j, k);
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
