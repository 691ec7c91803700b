// findSimilarContribution (paper Algorithm 1 and the mutation of §3.5): the candidates whose
// per-channel-normalised contribution is closest to the normalised positive residual. Closest
// unit vectors = largest cosine, so the score of candidate j is sum_c cos(r+_c, c_jc) in the
// weighted inner product of the objective. A linear scan over all candidates (kd-trees do not
// help in 3 N_s dimensions, as the paper notes), one blocked, multi-threaded pass.
#pragma once
#include <cstdint>
#include <vector>

#include "solver/least_squares_system.hpp"

namespace ilp::solver {

class ComplementSearch {
public:
    explicit ComplementSearch(const LeastSquaresSystem& system);

    // The `m` best candidates (best first; ties by index) for `residual` (interleaved
    // I_goal - I_res), skipping the sorted indices in `exclude`. Only the positive part of the
    // residual counts: a light can only add light (DESIGN §8: 6.4 % vs 11.2 % with the raw
    // residual). When nothing is missing anywhere, the goal itself is the query.
    std::vector<uint32_t> query(const std::vector<float>& residual, size_t m,
                                const std::vector<uint32_t>& exclude) const;

    size_t queries() const { return queries_; }
    double seconds() const { return seconds_; }

private:
    const LeastSquaresSystem* system_;
    std::vector<float> inv_norm_;   // 1 / |c_jc|_w, 0 for a candidate that misses channel c
    mutable std::vector<float> dots_;
    mutable size_t queries_ = 0;
    mutable double seconds_ = 0;
};

}  // namespace ilp::solver
