#include "solver/nelder_mead.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace ilp::solver {

NelderMeadResult nelder_mead_3d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible) {
    std::array<Vec3, 4> v;
    std::array<double, 4> f;
    v[0] = start;
    f[0] = start_value;
    size_t evals = 0;
    for (int d = 0; d < 3; ++d) {
        Vec3 p = start;
        p[d] += step;
        if (!admissible(p)) p[d] -= 2 * step;
        v[size_t(d) + 1] = p;
        f[size_t(d) + 1] = objective(p);
        ++evals;
    }
    while (evals < budget) {
        std::array<size_t, 4> order = {0, 1, 2, 3};
        std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return f[x] < f[y] || (f[x] == f[y] && x < y); });
        std::array<Vec3, 4> vs;
        std::array<double, 4> fs;
        for (size_t i = 0; i < 4; ++i) {
            vs[i] = v[order[i]];
            fs[i] = f[order[i]];
        }
        v = vs;
        f = fs;
        double size = 0;
        for (size_t i = 1; i < 4; ++i) size = std::max(size, double(length(v[i] - v[0])));
        if (size < 0.01 * step || (std::isfinite(f[3]) && f[3] - f[0] <= 1e-7 * std::max(f[0], 1e-12))) break;
        const Vec3 centroid = (v[0] + v[1] + v[2]) / 3.0f;
        auto at = [&](float t) { return centroid + (centroid - v[3]) * t; };
        const Vec3 xr = at(1.0f);
        const double fr = objective(xr);
        ++evals;
        if (fr < f[0]) {
            const Vec3 xe = at(2.0f);
            const double fe = objective(xe);
            ++evals;
            if (fe < fr) { v[3] = xe; f[3] = fe; } else { v[3] = xr; f[3] = fr; }
        } else if (fr < f[2]) {
            v[3] = xr;
            f[3] = fr;
        } else {
            const Vec3 xc = fr < f[3] ? at(0.5f) : at(-0.5f);
            const double fc = objective(xc);
            ++evals;
            if (fc < std::min(fr, f[3])) {
                v[3] = xc;
                f[3] = fc;
            } else {
                for (size_t i = 1; i < 4; ++i) {
                    v[i] = v[0] + (v[i] - v[0]) * 0.5f;
                    f[i] = objective(v[i]);
                    ++evals;
                }
            }
        }
    }
    size_t best = 0;
    for (size_t i = 1; i < 4; ++i)
        if (f[i] < f[best]) best = i;
    return {v[best], f[best], best, evals};
}

}  // namespace ilp::solver
