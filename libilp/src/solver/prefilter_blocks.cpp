#include "solver/prefilter_blocks.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "parallel/parallel_for.hpp"
#include "solver/kernels.hpp"

namespace ilp::solver {

namespace {

// gamma_n for the float sums of block_dot, n = the depth of its summation tree
// (d / 8 + 3 + 7 + 1 <= d + 11), taken twice: |block_dot(p, q) - p . q| <= gamma sum_k |p_k q_k|.
double rounding_factor(size_t d) {
    const double unit = std::ldexp(1.0, -24), depth = double(d + 11);
    return 2 * depth * unit / (1 - depth * unit);
}

// The approximate score p . q over d coordinates, in a fixed order: eight partial sums (lane t
// of lo / hi takes the coordinates k = t mod 8), which stay in registers in every build (an
// array of accumulators stayed in memory at -O1 and was checked on every access under
// AddressSanitizer), then the coordinates past the last multiple of 8. A sum can be taken in two
// steps with the same accumulators (run() over the first coordinates, then over the rest), with
// the same float sums in the same order; head() is the partial sum between them (in double: a
// bound needs no particular order). Every score and centre bound comes from here.
struct SplitDot {
    Float4 lo{}, hi{};

    // The next `count` coordinates (a multiple of 8): p[0, count) against q[0, count).
    void run(const float* p, const float* q, size_t count) {
        for (size_t k = 0; k + 8 <= count; k += 8) {
            lo += load4(p + k) * load4(q + k);
            hi += load4(p + k + 4) * load4(q + k + 4);
        }
    }
    double head() const {
        const Float4 s = lo + hi;
        return double(s[0]) + double(s[1]) + double(s[2]) + double(s[3]);
    }
    // The sum, once run() has covered the whole multiples of 8: the lanes summed, then the `left`
    // remaining coordinates p[0, left) against q[0, left).
    float finish(const float* p, const float* q, size_t left) const {
        float s = ((lo[0] + lo[1]) + (lo[2] + lo[3])) + ((hi[0] + hi[1]) + (hi[2] + hi[3]));
        for (size_t k = 0; k < left; ++k) s += p[k] * q[k];
        return s;
    }
};

// p . q in one go.
inline float block_dot(const float* p, const float* q, size_t d) {
    const size_t d8 = d / 8 * 8;
    SplitDot dot;
    dot.run(p, q, d8);
    return dot.finish(p + d8, q + d8, d - d8);
}

// A split score finished: `dot` has run over the first `head` coordinates, `rest` holds the
// other d - head of the vector.
inline float finish_split(SplitDot& dot, const float* rest, const float* q, size_t head, size_t d) {
    const size_t d8 = d / 8 * 8;
    dot.run(rest, q + head, d8 - head);
    return dot.finish(rest + (d8 - head), q + d8, d - d8);
}

}  // namespace

PrefilterBlocks::PrefilterBlocks(const std::vector<float>& projected, size_t d, size_t leaf) : d_(d) {
    const size_t n = d == 0 ? 0 : projected.size() / d;
    leaf = std::max<size_t>(1, leaf);
    index_.resize(n);
    std::iota(index_.begin(), index_.end(), uint32_t(0));
    for (float v : projected) finite_ = finite_ && std::isfinite(v);
    start_.push_back(0);
    if (finite_) {
        // Recursive median splits on the widest coordinate (the order: value, then index, so
        // the partition does not depend on the library's nth_element).
        std::vector<float> low(d), high(d);
        auto split = [&](auto&& self, size_t lo, size_t hi) -> void {
            if (hi - lo <= leaf) {
                start_.push_back(hi);
                return;
            }
            // Each member's vector read once, in order (the coordinates' spans together).
            std::copy_n(&projected[size_t(index_[lo]) * d], d, low.begin());
            std::copy_n(&projected[size_t(index_[lo]) * d], d, high.begin());
            for (size_t i = lo + 1; i < hi; ++i) {
                const float* v = &projected[size_t(index_[i]) * d];
                for (size_t k = 0; k < d; ++k) {
                    low[k] = std::min(low[k], v[k]);
                    high[k] = std::max(high[k], v[k]);
                }
            }
            size_t widest = 0;
            for (size_t k = 1; k < d; ++k)
                if (high[k] - low[k] > high[widest] - low[widest]) widest = k;
            const size_t mid = lo + (hi - lo) / 2;
            std::nth_element(index_.begin() + std::ptrdiff_t(lo), index_.begin() + std::ptrdiff_t(mid),
                             index_.begin() + std::ptrdiff_t(hi), [&](uint32_t x, uint32_t y) {
                                 const float vx = projected[size_t(x) * d + widest], vy = projected[size_t(y) * d + widest];
                                 return vx < vy || (vx == vy && x < y);
                             });
            self(self, lo, mid);
            self(self, mid, hi);
        };
        if (n > 0) split(split, 0, n);
    } else if (n > 0) {
        start_.push_back(n);
    }
    // In block order, each vector split into its first head_ coordinates and the rest, stored
    // apart: a query that stops most members after their heads reads them from one stream.
    head_ = d >= 64 ? d / 4 / 8 * 8 : 0;
    std::vector<float> ordered(n * d);  // N x d in block order (construction only)
    for (size_t i = 0; i < n; ++i)
        std::copy_n(projected.begin() + std::ptrdiff_t(size_t(index_[i]) * d), d, ordered.begin() + std::ptrdiff_t(i * d));
    heads_.resize(n * head_);
    rests_.resize(n * (d - head_));
    for (size_t i = 0; i < n; ++i) {
        std::copy_n(&ordered[i * d], head_, heads_.data() + i * head_);
        std::copy_n(&ordered[i * d + head_], d - head_, rests_.data() + i * (d - head_));
    }
    if (!finite_) return;
    // Per candidate: |p_j| and the norm of its coordinates past the first head_ (the early exit
    // of top()), both rounded up.
    norm_.resize(n);
    tail_.resize(n);
    for (size_t i = 0; i < n; ++i) {
        double all = 0, tail = 0;
        for (size_t k = 0; k < d; ++k) {
            const double v = double(ordered[i * d + k]) * double(ordered[i * d + k]);
            all += v;
            if (k >= head_) tail += v;
        }
        norm_[i] = std::sqrt(all) * (1 + 1e-10);
        tail_[i] = std::sqrt(tail) * (1 + 1e-10);
    }
    // Per block: a centre c_B (the mean, rounded to float, so that c_B . q is one more
    // block_dot), and the slack that turns block_dot(c_B, q) into a bound on every member's
    // block_dot, as a multiple of |q| (top()).
    const size_t nb = blocks();
    const double gamma = rounding_factor(d);
    // The centre (the mean, rounded to float) and slack of the members at positions [p0, p1).
    std::vector<double> c(d);
    auto ball = [&](size_t p0, size_t p1, float* centre, double& slack) {
        std::fill(c.begin(), c.end(), 0.0);
        for (size_t i = p0; i < p1; ++i)
            for (size_t k = 0; k < d; ++k) c[k] += double(ordered[i * d + k]);
        double cc = 0;
        for (size_t k = 0; k < d; ++k) {
            const float v = float(c[k] / double(p1 - p0));
            centre[k] = v;
            cc += double(v) * double(v);
        }
        double rho2 = 0, norm2 = 0;
        for (size_t i = p0; i < p1; ++i) {
            double r2 = 0, n2 = 0;
            for (size_t k = 0; k < d; ++k) {
                const double v = double(ordered[i * d + k]), e = v - double(centre[k]);
                r2 += e * e;
                n2 += v * v;
            }
            rho2 = std::max(rho2, r2);
            norm2 = std::max(norm2, n2);
        }
        // p_j . q = c_B . q + (p_j - c_B) . q <= c_B . q + rho_B |q| (exact values); the two
        // float sums are within gamma |c_B| |q| and gamma |p_j| |q| of theirs; the double sums
        // here and in top() carry relative errors near d 2^-53, covered by the 1e-10's.
        const double rho = std::sqrt(rho2), norm = std::sqrt(std::max(norm2, cc));
        slack = rho * (1 + 1e-10) + (gamma + 1e-10) * (std::sqrt(cc) + norm) * (1 + 1e-10);
        scale_ = std::max(scale_, norm);
    };
    centre_.assign(nb * d, 0.0f);
    slack_.assign(nb, 0.0);
    scale_ = 0;
    for (size_t b = 0; b < nb; ++b) ball(start_[b], start_[b + 1], &centre_[b * d], slack_[b]);
    // Groups of kGroup consecutive blocks (subtrees of the splits), bounded the same way: a query
    // bounds the groups first and only the blocks of the groups whose bound reaches the best so far.
    const size_t ng = (nb + kGroup - 1) / kGroup;
    group_centre_.assign(ng * d, 0.0f);
    group_slack_.assign(ng, 0.0);
    for (size_t g = 0; g < ng; ++g)
        ball(start_[g * kGroup], start_[std::min(nb, (g + 1) * kGroup)], &group_centre_[g * d], group_slack_[g]);
}

float PrefilterBlocks::score(size_t i, const float* q) const {
    SplitDot dot;
    dot.run(heads_.data() + i * head_, q, head_);
    return finish_split(dot, rests_.data() + i * (d_ - head_), q, head_, d_);
}

std::vector<ScoredCandidate> PrefilterBlocks::top_full(const float* q, size_t want, const std::vector<uint32_t>& exclude,
                                                       size_t& pool, unsigned threads) const {
    const size_t n = index_.size();
    std::vector<float> approx(n);
    parallel::parallel_partition(n, n >= 4096 ? std::max(1u, threads) : 1, [&](size_t i0, size_t i1, unsigned) {
        for (size_t i = i0; i < i1; ++i) approx[index_[i]] = score(i, q);
    });
    scored_ += n;
    offered_ += n;
    // The candidates not in the sorted list `exclude`, with their scores.
    std::vector<ScoredCandidate> scored;
    scored.reserve(n);
    size_t ex = 0;
    for (size_t j = 0; j < n; ++j) {
        while (ex < exclude.size() && exclude[ex] < j) ++ex;
        if (ex < exclude.size() && exclude[ex] == j) continue;
        scored.emplace_back(approx[j], uint32_t(j));
    }
    pool = scored.size();
    const size_t r = std::min(pool, want);
    std::nth_element(scored.begin(), scored.begin() + std::ptrdiff_t(r), scored.end(), ranks_before);
    scored.resize(r);
    return scored;
}

std::vector<ScoredCandidate> PrefilterBlocks::top(const float* q, size_t want, const std::vector<uint32_t>& exclude,
                                                  size_t& pool, bool prune, unsigned threads) const {
    const size_t n = index_.size(), d = d_;
    double q2 = 0;
    for (size_t k = 0; k < d; ++k) q2 += double(q[k]) * double(q[k]);
    // The bounds assume finite scores and an exclusion list sorted as documented; anything else
    // gets the full scan (which defines the result).
    if (!prune || !finite_ || !std::isfinite(q2) || !std::is_sorted(exclude.begin(), exclude.end()))
        return top_full(q, want, exclude, pool, threads);
    size_t excluded = 0;
    for (size_t i = 0; i < exclude.size(); ++i) excluded += exclude[i] < n && (i == 0 || exclude[i] != exclude[i - 1]);
    pool = n - excluded;
    const size_t r = std::min(pool, want);
    offered_ += n;
    if (r == 0) return {};
    const double qn = std::sqrt(q2) * (1 + 1e-10);
    if (!(scale_ * qn < 1e30)) return top_full(q, want, exclude, pool, threads);  // scores could overflow
    // Best first: the groups by bound, within a group its blocks by bound, each skipped (and
    // with it every later one, their bounds being lower) once the r best so far all beat it. Any
    // order gives the same result (a block is skipped only when none of its members can enter).
    const size_t nb = blocks(), ng = (nb + kGroup - 1) / kGroup;
    std::vector<double> group_bound(ng), bound(kGroup);
    for (size_t g = 0; g < ng; ++g)
        group_bound[g] = double(block_dot(&group_centre_[g * d], q, d)) + group_slack_[g] * qn + 1e-30;
    std::vector<uint32_t> groups(ng), order;
    std::iota(groups.begin(), groups.end(), uint32_t(0));
    // Heaps whose top is the highest bound (ties: the lower index): popped in the order a sort
    // would give, but only as far as the search goes.
    auto lower_group = [&](uint32_t x, uint32_t y) {
        return group_bound[x] < group_bound[y] || (group_bound[x] == group_bound[y] && x > y);
    };
    auto lower_block = [&](uint32_t x, uint32_t y) { return bound[x] < bound[y] || (bound[x] == bound[y] && x > y); };
    std::make_heap(groups.begin(), groups.end(), lower_group);
    // The best r so far in a heap, the worst of them on top.
    std::vector<ScoredCandidate> heap;
    heap.reserve(r);
    // A member's early exit: after its first head_ coordinates, its score is at most the partial
    // sum plus |p_tail| |q_tail| (Cauchy-Schwarz), plus the float rounding of both the partial
    // and the full sum (each within gamma sum_k |p_k q_k| <= gamma |p_j| |q| of its exact value).
    // Below the r-th best so far, it cannot enter, and the rest of its sum is skipped.
    double q_tail2 = 0;
    for (size_t k = head_; k < d; ++k) q_tail2 += double(q[k]) * double(q[k]);
    const double q_tail = std::sqrt(q_tail2) * (1 + 1e-10), round = 2 * (rounding_factor(d) + 1e-10) * qn;
    size_t exited = 0;
    for (size_t left_groups = ng; left_groups > 0; --left_groups) {
        std::pop_heap(groups.begin(), groups.begin() + std::ptrdiff_t(left_groups), lower_group);
        const uint32_t g = groups[left_groups - 1];
        if (heap.size() == r && group_bound[g] < double(heap.front().first)) break;
        const size_t b0 = g * kGroup, b1 = std::min(nb, b0 + kGroup);
        order.resize(b1 - b0);
        for (size_t b = b0; b < b1; ++b) {
            bound[b - b0] = double(block_dot(&centre_[b * d], q, d)) + slack_[b] * qn + 1e-30;
            order[b - b0] = uint32_t(b - b0);
        }
        std::make_heap(order.begin(), order.end(), lower_block);
        for (size_t left = order.size(); left > 0; --left) {
            std::pop_heap(order.begin(), order.begin() + std::ptrdiff_t(left), lower_block);
            const uint32_t o = order[left - 1];
            if (heap.size() == r && bound[o] < double(heap.front().first)) break;
            for (size_t i = start_[b0 + o]; i < start_[b0 + o + 1]; ++i) {
                SplitDot dot;
                dot.run(heads_.data() + i * head_, q, head_);
                if (head_ > 0 && heap.size() == r &&
                    dot.head() + tail_[i] * q_tail + round * norm_[i] + 1e-30 < double(heap.front().first)) {
                    ++exited;
                    continue;
                }
                const ScoredCandidate c{finish_split(dot, rests_.data() + i * (d - head_), q, head_, d), index_[i]};
                ++scored_;
                if (heap.size() == r && !ranks_before(c, heap.front())) continue;
                if (std::binary_search(exclude.begin(), exclude.end(), c.second)) continue;
                if (heap.size() < r) {
                    heap.push_back(c);
                    std::push_heap(heap.begin(), heap.end(), ranks_before);
                } else {
                    std::pop_heap(heap.begin(), heap.end(), ranks_before);
                    heap.back() = c;
                    std::push_heap(heap.begin(), heap.end(), ranks_before);
                }
            }
        }
    }
    exited_ += exited;
    return heap;
}

}  // namespace ilp::solver
