// findSimilarContribution (paper Algorithm 1 and the mutation of §3.5): the candidates whose
// per-channel-normalised contribution is closest to the normalised positive residual. Closest
// unit vectors = largest cosine, so the score of candidate j is sum_c cos(r+_c, c_jc) in the
// weighted inner product of the objective. A linear scan over all candidates (kd-trees do not
// help in 3 N_s dimensions, as the paper notes), one blocked, multi-threaded pass.
#pragma once
#include <cstdint>
#include <vector>

#include "ilp/progress.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/prefilter_blocks.hpp"

namespace ilp::solver {

// Prefilter (large problems): the normalised columns are projected once onto a d-dimensional
// basis of their span (randomised range finder, one power iteration); a query finds the best
// `rerank` candidates by their d-dimensional scores (solver/prefilter_blocks.hpp: exact, but
// skipping the blocks of candidates whose score bound cannot reach the best), then re-ranks
// them exactly. Results are exact whenever the true top m are among those re-ranked.
struct ComplementSearchOptions {
    size_t prefilter_dims = 0;   // 0: exact scan; else d (e.g. 128)
    size_t rerank = 96;          // candidates re-scored exactly after the prefilter
    unsigned threads = 0;
    // The prefilter's selection pruned by block bounds (solver/prefilter_blocks.hpp); false: every
    // candidate scored. The same results either way, bit for bit.
    bool prune = true;
};

// A query's first half, kept for reuse (ComplementSearch::shortlist): the prefilter's best
// candidates for one residual and exclusion list, enough to answer the same query with one more
// candidate excluded.
// Small (no vector of the sensors' size: the annealing keeps one per configuration it visits).
struct ComplementShortlist {
    size_t m = 0;                                 // the query size it serves
    std::vector<std::pair<float, uint32_t>> top;  // best first by approximate score (prefilter)
    size_t pool = 0;                              // candidates not excluded
    std::vector<uint32_t> exclude;                // exact scan (no prefilter): the exclusion list
};

class ComplementSearch {
public:
    explicit ComplementSearch(const LeastSquaresSystem& system, const ComplementSearchOptions& options = {},
                              const Progress& progress = {});

    // The `m` best candidates (best first; ties by index) for `residual` (interleaved
    // I_goal - I_res), skipping the sorted indices in `exclude`. Only the positive part of the
    // residual counts: a light can only add light (docs/method-findings.md: 6.4 % vs 11.2 % with the raw
    // residual). When nothing is missing anywhere, the goal itself is the query.
    std::vector<uint32_t> query(const std::vector<float>& residual, size_t m,
                                const std::vector<uint32_t>& exclude) const;

    // query(residual, m, exclude + {extra}) in two halves: shortlist() scores every candidate
    // once, query(shortlist, extra) re-ranks for one more excluded candidate. The same result
    // as query(), bit for bit: the top r of a total order without one element are the top r + 1
    // without that element (or without the last). The annealing asks for the complements of one
    // configuration less a light many times, excluding each time the light it dropped.
    // `residual` is given again to the second half (the one the shortlist was made from).
    ComplementShortlist shortlist(const std::vector<float>& residual, size_t m,
                                  const std::vector<uint32_t>& exclude) const;
    std::vector<uint32_t> query(const ComplementShortlist& shortlist, const std::vector<float>& residual,
                                uint32_t extra) const;
    // The exact scan, whatever the options (for measuring the prefilter's recall).
    std::vector<uint32_t> query_exact(const std::vector<float>& residual, size_t m,
                                      const std::vector<uint32_t>& exclude) const;

    size_t queries() const { return queries_; }
    double seconds() const { return seconds_; }
    double build_seconds() const { return build_seconds_; }
    size_t dims() const { return dims_; }
    // The prefilter's approximate scores computed and the candidates its queries covered (their
    // ratio: the fraction of candidates a query scores).
    size_t prefilter_scored() const { return prefilter_.scored(); }
    size_t prefilter_offered() const { return prefilter_.offered(); }
    size_t prefilter_exited() const { return prefilter_.exited(); }  // candidates whose score stopped early

private:
    std::vector<float> query_vector(const std::vector<float>& residual) const;
    // The query vector u in the prefilter's basis (d floats).
    std::vector<float> query_coordinates(const std::vector<float>& u) const;
    // The prefilter's best `want` candidates not in `exclude` for query vector u (no order); pool:
    // the candidates not excluded.
    std::vector<ScoredCandidate> prefilter_top(const std::vector<float>& u, size_t want,
                                               const std::vector<uint32_t>& exclude, size_t& pool) const;
    // The best m of `ranked` (best first by approximate score) by exact score.
    std::vector<uint32_t> rerank(std::vector<std::pair<float, uint32_t>> ranked, size_t m, const float* u) const;
    float exact_score(uint32_t j, const float* u) const;

    const LeastSquaresSystem* system_;
    ComplementSearchOptions options_;
    size_t dims_ = 0;
    std::vector<float> basis_;       // W^-1/2 Q: D x d, column-major (Q orthonormal)
    PrefilterBlocks prefilter_;      // basis^T v_j of every candidate, in blocks
    std::vector<float> inv_norm_;   // 1 / |c_jc|_w, 0 for a candidate that misses channel c
    mutable std::vector<float> dots_;
    mutable size_t queries_ = 0;
    mutable double seconds_ = 0;
    double build_seconds_ = 0;
};

}  // namespace ilp::solver
