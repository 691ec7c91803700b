#include "solver/complement_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace ilp::solver {

ComplementSearch::ComplementSearch(const LeastSquaresSystem& system) : system_(&system) {
    const size_t nl = system.candidates();
    inv_norm_.resize(3 * nl);
    for (size_t j = 0; j < nl; ++j)
        for (int c = 0; c < 3; ++c) {
            double n = system.norm(j)[c];
            inv_norm_[3 * j + c] = n > 0 ? float(1.0 / n) : 0.0f;
        }
}

std::vector<uint32_t> ComplementSearch::query(const std::vector<float>& residual, size_t m,
                                              const std::vector<uint32_t>& exclude) const {
    auto start = std::chrono::steady_clock::now();
    const LeastSquaresSystem& sys = *system_;
    const size_t n3 = sys.n3(), nl = sys.candidates();
    const std::vector<float>& w3 = sys.weights3();

    // Query vector: W r+, scaled per channel to unit weighted norm.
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
    sys.project_all(u.data(), dots_);

    std::vector<std::pair<float, uint32_t>> scored;
    scored.reserve(nl);
    size_t ex = 0;
    for (size_t j = 0; j < nl; ++j) {
        while (ex < exclude.size() && exclude[ex] < j) ++ex;
        if (ex < exclude.size() && exclude[ex] == j) continue;
        float s = dots_[3 * j] * inv_norm_[3 * j] + dots_[3 * j + 1] * inv_norm_[3 * j + 1] +
                  dots_[3 * j + 2] * inv_norm_[3 * j + 2];
        scored.emplace_back(s, uint32_t(j));
    }
    auto better = [](const std::pair<float, uint32_t>& a, const std::pair<float, uint32_t>& b) {
        return a.first > b.first || (a.first == b.first && a.second < b.second);
    };
    m = std::min(m, scored.size());
    std::partial_sort(scored.begin(), scored.begin() + static_cast<std::ptrdiff_t>(m), scored.end(), better);
    std::vector<uint32_t> out(m);
    for (size_t k = 0; k < m; ++k) out[k] = scored[k].second;
    ++queries_;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace ilp::solver
