#include "solver/least_squares_system.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "ilp/error.hpp"
#include "solver/kernels.hpp"
#include "parallel/parallel_for.hpp"

namespace ilp::solver {

LeastSquaresSystem::LeastSquaresSystem(const ContributionMatrix& matrix, const SensorSet& sensors,
                                       unsigned threads, const Progress& progress)
    : matrix_(&matrix), threads_(parallel::resolve_threads(threads)) {
    if (matrix.sensors() != sensors.size())
        throw Error("contribution matrix has " + std::to_string(matrix.sensors()) +
                    " sensors but the sensor set has " + std::to_string(sensors.size()));
    const size_t ns = sensors.size(), nl = matrix.candidates();
    w3_.resize(3 * ns);
    y_.resize(3 * ns);
    for (size_t i = 0; i < ns; ++i)
        for (int c = 0; c < 3; ++c) {
            w3_[3 * i + c] = sensors[i].weight;
            y_[3 * i + c] = sensors[i].target[c];
            yy_[c] += double(sensors[i].weight) * double(sensors[i].target[c]) * sensors[i].target[c];
        }
    b_.resize(nl);
    norm_.resize(nl);
    const size_t n3v = 3 * ns;
    bool grey_targets = true;
    for (size_t e = 0; e < n3v; e += 3) grey_targets &= y_[e] == y_[e + 1] && y_[e] == y_[e + 2];
    std::vector<char> grey_columns(nl, 0);
    std::vector<std::vector<BlockRun>> column_runs(nl);
    parallel::parallel_partition(nl, threads_, [&](size_t begin, size_t end, unsigned worker) {
        for (size_t j = begin; j < end; ++j) {
            const float* col = matrix.column(j);
            append_block_runs(col, n3v, kRunMergeGap, column_runs[j]);
            if (grey_targets) {
                bool g = true;
                for (size_t e = 0; e < n3v && g; e += 3) g = col[e] == col[e + 1] && col[e] == col[e + 2];
                grey_columns[j] = g;
            }
            double by[3], cc[3];
            // Only the column's nonzero blocks (the same sums bit for bit: dot3d_runs).
            const std::vector<BlockRun>& runs = column_runs[j];
            dot3d_runs(col, y_.data(), w3_.data(), n3v, runs.data(), runs.size(), by);
            dot3d_runs(col, col, w3_.data(), n3v, runs.data(), runs.size(), cc);
            for (int c = 0; c < 3; ++c) {
                b_[j][c] = by[c];
                norm_[j][c] = std::sqrt(cc[c]);
            }
            if (worker == 0 && (j - begin) % 1024 == 0)
                progress.report("nnls", 0.05 * double(j - begin) / double(end - begin));
        }
    });
    run_offset_.resize(nl + 1, 0);
    std::vector<size_t> block_offset(nl + 1, 0);  // column j's nonzero blocks start at block_offset[j]
    for (size_t j = 0; j < nl; ++j) {
        run_offset_[j + 1] = run_offset_[j] + column_runs[j].size();
        size_t blocks = 0;
        for (const BlockRun& r : column_runs[j]) blocks += r.end - r.begin;
        block_offset[j + 1] = block_offset[j] + blocks;
    }
    blocks_read_ = block_offset[nl];
    runs_.reserve(run_offset_[nl]);
    for (auto& r : column_runs) runs_.insert(runs_.end(), r.begin(), r.end());
    if (double(blocks_read_) <= kPackedShare * double(blocks_dense())) {
        const size_t tail0 = n3v / 24 * 24, tail = n3v - tail0;
        packed_offset_.resize(nl + 1);
        for (size_t j = 0; j <= nl; ++j) packed_offset_[j] = 24 * block_offset[j] + tail * j;
        packed_.resize(packed_offset_[nl]);
        parallel::parallel_partition(nl, threads_, [&](size_t begin, size_t end, unsigned) {
            for (size_t j = begin; j < end; ++j) {
                float* out = packed_.data() + packed_offset_[j];
                const float* col = matrix.column(j);
                for (const BlockRun& r : column_runs[j])
                    out = std::copy(col + 24 * size_t(r.begin), col + 24 * size_t(r.end), out);
                std::copy(col + tail0, col + n3v, out);
            }
        });
    }
    grey_ = grey_targets && std::all_of(grey_columns.begin(), grey_columns.end(), [](char g) { return g != 0; });
}

const Rgb3& LeastSquaresSystem::gram(uint32_t j, uint32_t k) {
    auto it = gram_.find(key(j, k));
    if (it != gram_.end()) return it->second;
    double g[3];
    dot3d(column(j), column(k), w3_.data(), n3(), g);
    return gram_[key(j, k)] = Rgb3{g[0], g[1], g[2]};
}

void LeastSquaresSystem::ensure_gram(const std::vector<uint32_t>& set) {
    size_t missing = 0;
    for (size_t a = 0; a < set.size(); ++a)
        for (size_t b = a; b < set.size(); ++b) missing += gram_.count(key(set[a], set[b])) == 0;
    if (missing < 2048) {
        for (size_t a = 0; a < set.size(); ++a)
            for (size_t b = a; b < set.size(); ++b) gram(set[a], set[b]);
        return;
    }
    // Many pairs: one GEMM per channel on the gathered, sqrt(w)-scaled columns.
    const size_t ns = sensors(), n = set.size();
    Eigen::MatrixXd x(ns, n);
    for (int c = 0; c < 3; ++c) {
        for (size_t a = 0; a < n; ++a) {
            const float* col = column(set[a]);
            for (size_t i = 0; i < ns; ++i) x(i, a) = std::sqrt(double(w3_[3 * i])) * col[3 * i + c];
        }
        Eigen::MatrixXd g = x.transpose() * x;
        for (size_t a = 0; a < n; ++a)
            for (size_t b = a; b < n; ++b) gram_[key(set[a], set[b])][c] = g(a, b);
    }
}

void LeastSquaresSystem::project_all(const float* v, std::vector<float>& out, const std::vector<char>* skip) const {
    const size_t nl = candidates();
    out.resize(3 * nl);
    const char* skipped = skip && skip->size() == nl ? skip->data() : nullptr;
    parallel::parallel_partition(nl, threads_, [&](size_t begin, size_t end, unsigned) {
        for (size_t j = begin; j < end; ++j) {
            if (skipped && skipped[j]) continue;
            double d[3];
            dot3f_column(j, v, d);
            out[3 * j] = float(d[0]);
            out[3 * j + 1] = float(d[1]);
            out[3 * j + 2] = float(d[2]);
        }
    });
}

Rgb3 LeastSquaresSystem::squared_error(const std::vector<uint32_t>& set, const std::vector<Rgb3>& a) {
    Rgb3 e = yy_;
    for (size_t p = 0; p < set.size(); ++p) {
        for (int c = 0; c < 3; ++c) e[c] -= 2 * a[p][c] * b_[set[p]][c];
        for (size_t q = 0; q < set.size(); ++q) {
            const Rgb3& g = gram(set[p], set[q]);
            for (int c = 0; c < 3; ++c) e[c] += a[p][c] * a[q][c] * g[c];
        }
    }
    for (auto& v : e) v = std::max(0.0, v);
    return e;
}

double LeastSquaresSystem::relative_error(const Rgb3& sq) const {
    double den = yy_[0] + yy_[1] + yy_[2];
    return den > 0 ? 100.0 * std::sqrt((sq[0] + sq[1] + sq[2]) / den) : 0.0;
}

std::vector<float> LeastSquaresSystem::residual(const std::vector<uint32_t>& set,
                                                const std::vector<Rgb3>& a) const {
    const size_t n3v = n3();
    std::vector<float> out(n3v);
    // Sensor blocks in parallel for large sets; every entry sums the lights in set order, so the
    // result does not depend on the thread count.
    constexpr size_t kBlock = 3 * 64;  // parallel_partition wants >= 64 items per thread
    const size_t blocks = (n3v + kBlock - 1) / kBlock;
    const unsigned t = set.size() * n3v >= (size_t(1) << 21) ? threads_ : 1;
    parallel::parallel_partition(blocks, t, [&](size_t b0, size_t b1, unsigned) {
        std::vector<double> r(kBlock);
        for (size_t blk = b0; blk < b1; ++blk) {
            const size_t e0 = blk * kBlock, e1 = std::min(n3v, e0 + kBlock), n = e1 - e0;
            for (size_t e = 0; e < n; ++e) r[e] = y_[e0 + e];
            for (size_t p = 0; p < set.size(); ++p) {
                const float* col = column(set[p]) + e0;
                const Rgb3& ap = a[p];
                for (size_t e = 0; e < n; e += 3) {
                    r[e] -= ap[0] * col[e];
                    r[e + 1] -= ap[1] * col[e + 1];
                    r[e + 2] -= ap[2] * col[e + 2];
                }
            }
            for (size_t e = 0; e < n; ++e) out[e0 + e] = float(r[e]);
        }
    });
    return out;
}

}  // namespace ilp::solver
