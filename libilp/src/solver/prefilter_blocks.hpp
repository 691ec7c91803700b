// The complement prefilter's selection (solver/complement_search.hpp): the r candidates with the
// best approximate scores p_j . q, exact but pruned. The projected candidates p_j are grouped at
// construction into blocks of nearby vectors (recursive median splits on the widest
// coordinate), each with a centre c_B and a radius rho_B >= |p_j - c_B|, and the blocks into
// groups of 16 consecutive ones (subtrees of the splits) bounded the same way. A query bounds
// every score in a group or block B by c_B . q + rho_B |q| plus the float rounding of the sums,
// visits the groups and, inside each, the blocks best bound first, and stops at the first whose
// bound cannot reach the r-th best score found so far. A member's sum stops after its first d / 4
// coordinates when the partial sum plus |p_tail| |q_tail| (plus rounding) cannot reach it either
// (effective when the leading coordinates carry most of the energy: the complement search turns
// its basis to principal axes for this).
// Every score it completes is the same float expression, in the same order, as the full scan's,
// so the selection is the full scan's, bit for bit, ties included.
#pragma once
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace ilp::solver {

using ScoredCandidate = std::pair<float, uint32_t>;  // (approximate score, candidate index)

// The prefilter's total order: higher score first, then lower index.
inline bool ranks_before(const ScoredCandidate& a, const ScoredCandidate& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
}

class PrefilterBlocks {
public:
    PrefilterBlocks() = default;
    // projected: N x d, candidate j's vector at [j * d, (j + 1) * d). leaf: the largest block
    // (16: on the 20,000-candidate bench_stages problems a query scored 17-37 % of the
    // candidates, against about 24-50 % with 32 at half the block bounds' cost, and 10-25 % with
    // 8 at twice it, which made the cut search slower).
    PrefilterBlocks(const std::vector<float>& projected, size_t d, size_t leaf = 16);

    // The min(pool, want) best candidates (ranks_before, in no particular order) by approximate
    // score for q (d floats), skipping the indices in `exclude` (sorted); pool: the candidates
    // not excluded. prune = false: the full scan (every score, then a selection), the
    // reference the pruned search must equal. threads: the full scan's workers.
    std::vector<ScoredCandidate> top(const float* q, size_t want, const std::vector<uint32_t>& exclude,
                                     size_t& pool, bool prune = true, unsigned threads = 1) const;

    size_t candidates() const { return index_.size(); }
    size_t blocks() const { return start_.empty() ? 0 : start_.size() - 1; }
    // Candidate scores computed and candidates offered (N per query) so far: their ratio is the
    // fraction of the candidates a query scores.
    size_t scored() const { return scored_; }
    size_t offered() const { return offered_; }
    // Members whose sum stopped early (their bound after the first coordinates below the r-th best).
    size_t exited() const { return exited_; }

private:
    // The score of the candidate at block-order position i: block_dot's sums, bit for bit.
    float score(size_t i, const float* q) const;
    std::vector<ScoredCandidate> top_full(const float* q, size_t want, const std::vector<uint32_t>& exclude,
                                          size_t& pool, unsigned threads) const;

    size_t d_ = 0;
    // p_j in block order, split: the first head_ coordinates (N x head_) and the rest
    // (N x (d - head_)).
    std::vector<float> heads_, rests_;
    std::vector<uint32_t> index_;    // block order -> candidate index
    std::vector<size_t> start_;      // block b holds positions [start_[b], start_[b + 1])
    std::vector<float> centre_;      // blocks x d: c_B
    std::vector<double> slack_;      // bound_B = block_dot(c_B, q) + slack_B |q|
    static constexpr size_t kGroup = 16;  // blocks per group
    std::vector<float> group_centre_;     // groups x d, and their slacks: the groups' bounds
    std::vector<double> group_slack_;
    double scale_ = 0;               // the largest |p_j| and |c_B|
    bool finite_ = true;             // every projected coordinate finite (else: the full scan)
    size_t head_ = 0;                // coordinates summed before a member's early exit (0: none)
    std::vector<double> norm_, tail_; // per position: |p_j| and |p_j past head_|, rounded up
    mutable size_t scored_ = 0, offered_ = 0, exited_ = 0;
};

}  // namespace ilp::solver
