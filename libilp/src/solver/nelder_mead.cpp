#include "solver/nelder_mead.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace ilp::solver {

namespace {

// The simplex's comparisons on values that may be known only within bounds (ScreenedValue):
// decided from the bounds where they settle it, otherwise on the exact values, fetched then. A
// value whose bounds contain its exact value therefore compares exactly as the exact value would.
// Where both are bracketed, the wider bracket is resolved first and the comparison tried again
// on the exact value and the other's bracket (often enough to settle it, one exact value instead
// of two); the decision is the same either way.
template <class Eval>
struct Compare {
    Eval& eval;
    void exact(ScreenedValue& v) const {
        if (!v.exact) eval.resolve(v);
    }
    // Resolves one of two values, at least one of them bracketed: the one with the wider bracket
    // (the first on equal widths).
    void resolve_one(ScreenedValue& a, ScreenedValue& b) const {
        if (a.exact) return exact(b);
        if (b.exact) return exact(a);
        if (b.hi - b.lo > a.hi - a.lo) exact(b); else exact(a);
    }
    // a < b
    bool less(ScreenedValue& a, ScreenedValue& b) const {
        for (int round = 0; round < 2 && !(a.exact && b.exact); ++round) {
            if (a.hi < b.lo) return true;
            if (a.lo >= b.hi) return false;
            resolve_one(a, b);
        }
        exact(a);
        exact(b);
        return a.lo < b.lo;
    }
    // a == b
    bool equal(ScreenedValue& a, ScreenedValue& b) const {
        for (int round = 0; round < 2 && !(a.exact && b.exact); ++round) {
            if (a.hi < b.lo || b.hi < a.lo) return false;
            resolve_one(a, b);
        }
        exact(a);
        exact(b);
        return a.lo == b.lo;
    }
    // The stopping test on the values: isfinite(fn) && fn - f0 <= 1e-7 max(f0, 1e-12). Rounding
    // is monotone, so the bounds' extremes bound the computed difference and threshold.
    bool agree(ScreenedValue& f0, ScreenedValue& fn) const {
        auto test = [](double lo0, double hi_n) { return hi_n - lo0 <= 1e-7 * std::max(lo0, 1e-12); };
        for (int round = 0; round < 2 && !(f0.exact && fn.exact); ++round) {
            if (std::isfinite(fn.lo) && std::isfinite(fn.hi)) {
                if (test(f0.lo, fn.hi)) return true;
                if (!(fn.lo - f0.hi <= 1e-7 * std::max(f0.hi, 1e-12))) return false;
            }
            resolve_one(f0, fn);
        }
        exact(f0);
        exact(fn);
        return std::isfinite(fn.lo) && test(f0.lo, fn.lo);
    }
};

// N-dimensional simplex (N = 2 or 3) over the first N coordinates of Vec3 points; the others
// stay as in `start`. The arithmetic for N = 3 is the original 3-D method's, operation by
// operation, so its results did not change when the 2-D case was added (nor when the values
// became screened ones: on exact values every comparison is the plain one).
template <size_t N, class Eval>
NelderMeadResult nelder_mead(Vec3 start, double start_value, float step, size_t budget, Eval& objective,
                             const std::function<bool(Vec3)>& admissible) {
    constexpr size_t M = N + 1;
    const Compare<Eval> cmp{objective};
    std::array<Vec3, M> v;
    std::array<ScreenedValue, M> f;
    v[0] = start;
    f[0] = ScreenedValue::known(start_value);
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
        std::sort(order.begin(), order.end(),
                  [&](size_t x, size_t y) { return cmp.less(f[x], f[y]) || (cmp.equal(f[x], f[y]) && x < y); });
        std::array<Vec3, M> vs;
        std::array<ScreenedValue, M> fs;
        for (size_t i = 0; i < M; ++i) {
            vs[i] = v[order[i]];
            fs[i] = f[order[i]];
        }
        v = vs;
        f = fs;
        double size = 0;
        for (size_t i = 1; i < M; ++i) size = std::max(size, double(length(v[i] - v[0])));
        if (size < 0.01 * step || cmp.agree(f[0], f[N])) break;
        Vec3 sum = v[0];
        for (size_t i = 1; i < N; ++i) sum = sum + v[i];
        const Vec3 centroid = sum / float(N);
        auto at = [&](float t) { return centroid + (centroid - v[N]) * t; };
        const Vec3 xr = at(1.0f);
        ScreenedValue fr = objective(xr);
        ++evals;
        if (cmp.less(fr, f[0])) {
            const Vec3 xe = at(2.0f);
            ScreenedValue fe = objective(xe);
            ++evals;
            if (cmp.less(fe, fr)) { v[N] = xe; f[N] = fe; } else { v[N] = xr; f[N] = fr; }
        } else if (cmp.less(fr, f[N - 1])) {
            v[N] = xr;
            f[N] = fr;
        } else {
            const Vec3 xc = cmp.less(fr, f[N]) ? at(0.5f) : at(-0.5f);
            ScreenedValue fc = objective(xc);
            ++evals;
            // fc < std::min(fr, f[N]), std::min's choice included (it returns fr unless f[N] < fr).
            ScreenedValue& lower = cmp.less(f[N], fr) ? f[N] : fr;
            if (cmp.less(fc, lower)) {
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
        if (cmp.less(f[i], f[best])) best = i;
    cmp.exact(f[best]);
    return {v[best], f[best].lo, best, evals};
}

// A plain objective: every value exact.
struct PlainValues {
    const std::function<double(Vec3)>& objective;
    ScreenedValue operator()(Vec3 p) const { return ScreenedValue::known(objective(p)); }
    void resolve(ScreenedValue&) const {}
};

// A screened one.
struct ScreenedValues {
    ScreenedObjective& objective;
    ScreenedValue operator()(Vec3 p) const { return objective.screen(p); }
    void resolve(ScreenedValue& v) const { v = ScreenedValue::known(objective.exact(v.id)); }
};

}  // namespace

NelderMeadResult nelder_mead_3d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible) {
    PlainValues values{objective};
    return nelder_mead<3>(start, start_value, step, budget, values, admissible);
}

NelderMeadResult nelder_mead_2d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible) {
    PlainValues values{objective};
    return nelder_mead<2>(start, start_value, step, budget, values, admissible);
}

namespace {

// Values at mount coordinates u: the objective's at the world point place(frame, u).
template <class Eval, class Place>
struct OnMount {
    Eval& values;
    Place place;
    ScreenedValue operator()(Vec3 u) const { return values(place(u)); }
    void resolve(ScreenedValue& v) const { values.resolve(v); }
};

template <class Eval>
LightMove simplex_move_of(const CandidateSet& candidates, Vec3 start, double start_value, float step, size_t budget,
                          Eval& values) {
    LightMove out;
    if (candidates.mounted()) {
        const CandidateSet::MoveFrame frame = candidates.move_frame(start);
        auto at = [&](Vec3 u) { return candidates.place(frame, &u.x); };
        OnMount<Eval, decltype(at)> on_mount{values, at};
        out.nm = nelder_mead<2>(Vec3{}, start_value, step, budget, on_mount,
                                [&](Vec3 u) { return candidates.admissible(at(u)); });
        out.best = out.nm.index == 0 && out.nm.best == Vec3{} ? start : at(out.nm.best);
    } else {
        out.nm = nelder_mead<3>(start, start_value, step, budget, values,
                                [&](Vec3 p) { return candidates.admissible(p); });
        out.best = out.nm.best;
    }
    return out;
}

}  // namespace

LightMove simplex_move(const CandidateSet& candidates, Vec3 start, double start_value, float step, size_t budget,
                       const std::function<double(Vec3)>& objective) {
    PlainValues values{objective};
    return simplex_move_of(candidates, start, start_value, step, budget, values);
}

LightMove simplex_move(const CandidateSet& candidates, Vec3 start, double start_value, float step, size_t budget,
                       ScreenedObjective& objective) {
    ScreenedValues values{objective};
    return simplex_move_of(candidates, start, start_value, step, budget, values);
}

}  // namespace ilp::solver
