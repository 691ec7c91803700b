// The weighted least-squares system every solver stage shares (paper Eq. 2):
//   minimise  sum_i w_i * sum_c (I_goal(s_i, c) - sum_j a_jc * C(j, i, c))^2,   a >= 0,
// with the three channels independent. Built once from the contribution matrix: targets,
// weights, A^T W y and column norms for every candidate, plus a lazily filled Gram cache for the
// small sets that the tree and the annealing work on.
#pragma once
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "ilp/contribution.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"
#include "solver/kernels.hpp"

namespace ilp::solver {

using Rgb3 = std::array<double, 3>;

class LeastSquaresSystem {
public:
    LeastSquaresSystem(const ContributionMatrix& matrix, const SensorSet& sensors, unsigned threads,
                       const Progress& progress = {});

    size_t candidates() const { return matrix_->candidates(); }
    size_t sensors() const { return matrix_->sensors(); }
    size_t n3() const { return 3 * matrix_->sensors(); }
    unsigned threads() const { return threads_; }
    const float* column(size_t j) const { return matrix_->column(j); }

    const std::vector<float>& weights3() const { return w3_; }   // w_i repeated per channel
    const std::vector<float>& target() const { return y_; }      // I_goal, interleaved
    const Rgb3& yy() const { return yy_; }                        // y^T W y per channel
    const Rgb3& b(size_t j) const { return b_[j]; }               // c_j^T W y
    const Rgb3& norm(size_t j) const { return norm_[j]; }         // sqrt(c_j^T W c_j)
    // Every target and every column has three equal channels (a white goal lit by white direct
    // light): then every channel's problem is the same, bit for bit, and solving one suffices.
    bool grey() const { return grey_; }

    // c_j^T W c_k per channel, computed once per pair and cached.
    const Rgb3& gram(uint32_t j, uint32_t k);
    // Fills the cache for every pair of `set` (a GEMM when many pairs are missing).
    void ensure_gram(const std::vector<uint32_t>& set);

    // out[3j + c] = sum_i C(j, i, c) * v[3i + c] for every candidate (parallel, thread-count
    // independent). `v` is interleaved like a column, finite.
    // With `skip` (one flag per candidate): the flagged candidates' entries are left as they
    // were (out must then hold 3 * candidates() entries already), the others as above.
    void project_all(const float* v, std::vector<float>& out, const std::vector<char>* skip = nullptr) const;
    // One candidate's dot3f(column(j), v), bit for bit, reading only the column's nonzero
    // 8-sensor blocks (most columns are zero over most sensors: shadows, other rooms).
    void dot3f_column(size_t j, const float* v, double out[3]) const {
        const BlockRun* runs = runs_.data() + run_offset_[j];
        const size_t n_runs = run_offset_[j + 1] - run_offset_[j];
        if (packed_.empty())
            dot3f_runs(column(j), v, n3(), runs, n_runs, out);
        else
            dot3f_packed(packed_.data() + packed_offset_[j], v, n3(), runs, n_runs, out);
    }
    // r[e] -= x[e % 3] * column(j)[e] for every entry e (double products and differences, as
    // a loop over the whole column does), reading only the column's nonzero 8-sensor blocks and
    // the tail: a skipped entry is 0 and x >= 0 is finite, so it would subtract a zero, which
    // leaves r[e] unchanged (up to the sign of a zero r[e], were the column entry -0).
    void subtract_column(size_t j, const double x[3], double* r) const {
        const BlockRun* runs = runs_.data() + run_offset_[j];
        const size_t n_runs = run_offset_[j + 1] - run_offset_[j];
        const float* col = column(j);
        const float* p = packed_.empty() ? nullptr : packed_.data() + packed_offset_[j];
        const double x0 = x[0], x1 = x[1], x2 = x[2];
        for (size_t k = 0; k < n_runs; ++k) {
            const size_t e0 = 24 * size_t(runs[k].begin), e1 = 24 * size_t(runs[k].end);
            const float* src = p ? p : col + e0;
            double* rr = r + e0;
            for (size_t e = 0; e < e1 - e0; e += 3) {
                rr[e] -= x0 * src[e];
                rr[e + 1] -= x1 * src[e + 1];
                rr[e + 2] -= x2 * src[e + 2];
            }
            if (p) p += e1 - e0;
        }
        const float* tail = p ? p : col + n3() / 24 * 24;  // past the runs in packed_, or in the column
        for (size_t e = n3() / 24 * 24, t = 0; e < n3(); e += 3, t += 3) {
            r[e] -= x0 * tail[t];
            r[e + 1] -= x1 * tail[t + 1];
            r[e + 2] -= x2 * tail[t + 2];
        }
    }
    // Column j's nonzero 8-sensor blocks as runs [begin, end) of block indices (entries 24 begin
    // to 24 end); the entries past the last whole block (from 24 (n3 / 24) on) are not covered.
    const BlockRun* column_runs(size_t j, size_t& count) const {
        count = run_offset_[j + 1] - run_offset_[j];
        return runs_.data() + run_offset_[j];
    }
    // 8-sensor blocks read per pass over all candidates, and the dense count (for benchmarks).
    size_t blocks_read() const { return blocks_read_; }
    size_t runs() const { return runs_.size(); }
    size_t blocks_dense() const { return candidates() * (n3() / 24); }

    // Squared weighted error per channel of presence factors `a` on `set`, from the Gram cache.
    Rgb3 squared_error(const std::vector<uint32_t>& set, const std::vector<Rgb3>& a);
    // Relative L2 error in %: 100 * sqrt(sum_c err_c / sum_c yy_c).
    double relative_error(const Rgb3& squared) const;

    // y - sum_j a_j c_j, interleaved (double precision accumulation, float result).
    std::vector<float> residual(const std::vector<uint32_t>& set, const std::vector<Rgb3>& a) const;

private:
    static uint64_t key(uint32_t j, uint32_t k) {
        return j < k ? (uint64_t(j) << 32 | k) : (uint64_t(k) << 32 | j);
    }
    const ContributionMatrix* matrix_;
    unsigned threads_;
    std::vector<float> w3_, y_;
    Rgb3 yy_{};
    bool grey_ = false;
    std::vector<Rgb3> b_, norm_;
    // Zero gaps of up to this many blocks are read through (cheaper than a new run).
    static constexpr size_t kRunMergeGap = 1;
    std::vector<size_t> run_offset_;  // column j's runs: runs_[run_offset_[j], run_offset_[j + 1])
    std::vector<BlockRun> runs_;
    size_t blocks_read_ = 0;           // the runs' blocks, all columns
    // The runs' blocks copied out column by column (column j's from packed_offset_[j]), each
    // column's tail past its last whole block after them, kept when the blocks are at most
    // kPackedShare of the matrix (else the runs are read in place): a pass then streams only the
    // nonzero part. Empty when not kept.
    static constexpr double kPackedShare = 0.6;
    std::vector<float> packed_;
    std::vector<size_t> packed_offset_;
    std::unordered_map<uint64_t, Rgb3> gram_;
};

}  // namespace ilp::solver
