#include "solver/nelder_mead.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace ilp::solver {

namespace {

// N-dimensional simplex (N = 2 or 3) over the first N coordinates of Vec3 points; the others
// stay as in `start`. The arithmetic for N = 3 is the original 3-D method's, operation by
// operation, so its results did not change when the 2-D case was added.
template <size_t N>
NelderMeadResult nelder_mead(Vec3 start, double start_value, float step, size_t budget,
                             const std::function<double(Vec3)>& objective,
                             const std::function<bool(Vec3)>& admissible) {
    constexpr size_t M = N + 1;
    std::array<Vec3, M> v;
    std::array<double, M> f;
    v[0] = start;
    f[0] = start_value;
    size_t evals = 0;
    for (int d = 0; d < int(N); ++d) {
        Vec3 p = start;
        p[d] += step;
        if (!admissible(p)) p[d] -= 2 * step;
        v[size_t(d) + 1] = p;
        f[size_t(d) + 1] = objective(p);
        ++evals;
    }
    while (evals < budget) {
        std::array<size_t, M> order;
        for (size_t i = 0; i < M; ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return f[x] < f[y] || (f[x] == f[y] && x < y); });
        std::array<Vec3, M> vs;
        std::array<double, M> fs;
        for (size_t i = 0; i < M; ++i) {
            vs[i] = v[order[i]];
            fs[i] = f[order[i]];
        }
        v = vs;
        f = fs;
        double size = 0;
        for (size_t i = 1; i < M; ++i) size = std::max(size, double(length(v[i] - v[0])));
        if (size < 0.01 * step || (std::isfinite(f[N]) && f[N] - f[0] <= 1e-7 * std::max(f[0], 1e-12))) break;
        Vec3 sum = v[0];
        for (size_t i = 1; i < N; ++i) sum = sum + v[i];
        const Vec3 centroid = sum / float(N);
        auto at = [&](float t) { return centroid + (centroid - v[N]) * t; };
        const Vec3 xr = at(1.0f);
        const double fr = objective(xr);
        ++evals;
        if (fr < f[0]) {
            const Vec3 xe = at(2.0f);
            const double fe = objective(xe);
            ++evals;
            if (fe < fr) { v[N] = xe; f[N] = fe; } else { v[N] = xr; f[N] = fr; }
        } else if (fr < f[N - 1]) {
            v[N] = xr;
            f[N] = fr;
        } else {
            const Vec3 xc = fr < f[N] ? at(0.5f) : at(-0.5f);
            const double fc = objective(xc);
            ++evals;
            if (fc < std::min(fr, f[N])) {
                v[N] = xc;
                f[N] = fc;
            } else {
                for (size_t i = 1; i < M; ++i) {
                    v[i] = v[0] + (v[i] - v[0]) * 0.5f;
                    f[i] = objective(v[i]);
                    ++evals;
                }
            }
        }
    }
    size_t best = 0;
    for (size_t i = 1; i < M; ++i)
        if (f[i] < f[best]) best = i;
    return {v[best], f[best], best, evals};
}

}  // namespace

NelderMeadResult nelder_mead_3d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible) {
    return nelder_mead<3>(start, start_value, step, budget, objective, admissible);
}

NelderMeadResult nelder_mead_2d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible) {
    return nelder_mead<2>(start, start_value, step, budget, objective, admissible);
}

LightMove simplex_move(const CandidateSet& candidates, Vec3 start, double start_value, float step, size_t budget,
                       const std::function<double(Vec3)>& objective) {
    LightMove out;
    if (candidates.mounted()) {
        const CandidateSet::MoveFrame frame = candidates.move_frame(start);
        auto at = [&](Vec3 u) { return candidates.place(frame, &u.x); };
        out.nm = nelder_mead_2d(
            Vec3{}, start_value, step, budget, [&](Vec3 u) { return objective(at(u)); },
            [&](Vec3 u) { return candidates.admissible(at(u)); });
        out.best = out.nm.index == 0 && out.nm.best == Vec3{} ? start : at(out.nm.best);
    } else {
        out.nm = nelder_mead_3d(start, start_value, step, budget, objective,
                                [&](Vec3 p) { return candidates.admissible(p); });
        out.best = out.nm.best;
    }
    return out;
}

}  // namespace ilp::solver
