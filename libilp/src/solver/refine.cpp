#include "solver/refine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "ilp/error.hpp"
#include "solver/column_cache.hpp"
#include "solver/kernels.hpp"
#include "solver/nelder_mead.hpp"
#include "solver/nnls.hpp"

namespace ilp::solver {

namespace {

// Lawson-Hanson's stopping test for every NNLS of the refinement (State::solve and the screened
// moves): a variable at zero may enter while its gradient exceeds this times sqrt(G_jj) |y|.
// The gradient's own rounding is about k^1.5 eps of that scale (~1e-13 at 64 lights), so 1e-12
// stops above the noise up to a few hundred lights. The screened moves' brackets grow with it
// (ScreenedMove): at the former 1e-10 they could not separate half the simplex points of a
// 64-light design, each then solved from zero; at 1e-12 a third as many (same designs).
constexpr double kRefineTolerance = 1e-12;

// The configuration being refined: one contribution column per light, their Gram matrices and
// right-hand sides, so that moving one light costs one estimator call and k inner products.
struct State {
    const LeastSquaresSystem* sys;
    std::vector<Vec3> pos;
    std::vector<int64_t> candidate;
    std::vector<std::vector<float>> col;
    // Per light, the blocks of sensors (64 runs of consecutive indices) where its column is
    // nonzero: two lights whose masks do not meet share no sensor, so their Gram entry is an
    // exact +0 (what the sum of zero products gives) without a pass over either column.
    // Refreshed (refresh_mask) wherever a column is written.
    std::vector<uint64_t> mask;
    std::vector<Rgb3> b;
    std::vector<std::vector<Rgb3>> g;  // g[p][q]
    // Per light, a column added to every estimator evaluation of it (RefineOptions::addend);
    // empty = none.
    std::vector<std::vector<float>> addend;
    ColumnCache* cache = nullptr;  // RefineOptions::columns

    size_t size() const { return pos.size(); }

    static uint64_t blocks_of(const NonzeroSensors& nz, size_t sensors) {
        uint64_t m = 0;
        nz.for_each([&](uint32_t i) { m |= uint64_t(1) << (uint64_t(i) * 64 / sensors); });
        return m;
    }
    void refresh_mask(size_t l) {
        mask.resize(size());
        NonzeroSensors nz;
        nz.assign(col[l].data(), col[l].size());
        mask[l] = blocks_of(nz, sys->n3() / 3);
    }
    void refresh_masks() {
        for (size_t l = 0; l < size(); ++l) refresh_mask(l);
    }

    // Light l's column at p: the estimator's, plus its addend.
    void evaluate(const ColumnSource& source, size_t l, Vec3 p, std::vector<float>& out) const {
        if (l < addend.size() && !addend[l].empty()) {
            source.columns(&p, 1, out.data());
            for (size_t e = 0; e < out.size(); ++e) out[e] = std::max(0.0f, out[e] + addend[l][e]);
            return;
        }
        if (cache && cache->find(p, out.data())) return;
        source.columns(&p, 1, out.data());
        if (cache) cache->insert(p, out.data());
    }

    // Column c's nonzero sensors and weighted copy there (the scratch below, for dot3s against
    // c); returns c's sensor-block mask.
    uint64_t weigh(const std::vector<float>& c) const {
        const size_t n3 = sys->n3();
        weighted.resize(n3);
        pattern.assign(c.data(), n3);
        weighted_copy_at(c.data(), sys->weights3().data(), pattern, weighted.data());
        return blocks_of(pattern, n3 / 3);
    }
    // c^T W y for the column weigh() (inner_row() calls it) was last given: dot3s(c w, y) is
    // dot3d(c, y, w) bit for bit ((c w) y and (c y) w round the same exact product once; a
    // skipped sensor adds a zero), at the cost of c's nonzeros only.
    Rgb3 weighed_rhs() const {
        double v[3];
        dot3s(weighted.data(), pattern, sys->target().data(), v);
        return {v[0], v[1], v[2]};
    }
    // out[q] = c^T W col[q] per channel for every light q, except out[self] = c^T W c (the light
    // c replaces); dot3d's values bit for bit, with c weighted once.
    void inner_row(const std::vector<float>& c, size_t self, std::vector<Rgb3>& out) const {
        out.resize(size());
        inner_row(c, self, out.data());
    }
    void inner_row(const std::vector<float>& c, size_t self, Rgb3* out) const {
        const uint64_t blocks = weigh(c);
        double v[3];
        for (size_t q = 0; q < size(); ++q) {
            if (q != self && (mask[q] & blocks) == 0) {
                out[q] = {0, 0, 0};
                continue;
            }
            dot3s(weighted.data(), pattern, q == self ? c.data() : col[q].data(), v);
            out[q] = {v[0], v[1], v[2]};
        }
    }
    mutable std::vector<double> weighted;  // weigh()'s scratch
    mutable NonzeroSensors pattern;

    // NNLS on the current Gram, with light `l` optionally replaced by (gl, bl); returns the error
    // in % and the factors.
    double solve(std::vector<Rgb3>& a, size_t l = size_t(-1), const std::vector<Rgb3>* gl = nullptr,
                 const Rgb3* bl = nullptr) const {
        const size_t k = size();
        a.assign(k, Rgb3{0, 0, 0});
        std::vector<double> G(k * k), bb(k), x(k, 0.0);
        Rgb3 sq{};
        for (int c = 0; c < 3; ++c) {
            if (sys->grey() && c > 0) {  // three identical channels: solved once
                for (size_t p = 0; p < k; ++p) a[p][size_t(c)] = a[p][0];
                sq[size_t(c)] = sq[0];
                continue;
            }
            for (size_t p = 0; p < k; ++p) {
                for (size_t q = 0; q < k; ++q) {
                    double v = (p == l && gl) ? (*gl)[q][c] : (q == l && gl) ? (*gl)[p][c] : g[p][q][c];
                    G[q * k + p] = v;
                }
                bb[p] = (p == l && bl) ? (*bl)[c] : b[p][c];
                x[p] = 0;
            }
            nnls_gram(G.data(), bb.data(), k, x.data(), kRefineTolerance, std::sqrt(sys->yy()[c]));
            for (size_t p = 0; p < k; ++p) a[p][c] = x[p];
            sq[c] = squared_error(G.data(), bb.data(), x.data(), k, sys->yy()[c]);
        }
        return sys->relative_error(sq);
    }
    // |y|^2 - 2 b.x + x.G x (>= 0) for one channel's solve (G: k x k, as solve builds it).
    static double squared_error(const double* G, const double* bb, const double* x, size_t k, double yy) {
        double e = yy;
        for (size_t p = 0; p < k; ++p) {
            double gx = 0;
            for (size_t q = 0; q < k; ++q) gx += G[q * k + p] * x[q];
            e += x[p] * (gx - 2 * bb[p]);
        }
        return std::max(0.0, e);
    }
};

// Light l's simplex on screened values (ScreenedObjective): the NNLS of every other light is
// solved once and kept factored per channel (one for a grey problem), so that a trial point of l
// costs one appended Gram row and a few Lawson-Hanson steps from the others' optimum (O(k^2)),
// instead of State::solve's NNLS of all k lights from zero (O(k^3)). The two solves stop at
// different points of the same problem, so their errors differ; the bracket below bounds the
// difference, and the simplex asks for State::solve's value (exact()) only where a bracket does
// not settle a comparison. Its moves are therefore those it would make on State::solve's values.
//
// The bracket. Both solves stop at a non-negative x where every variable outside the passive set
// has gradient w_j = b_j - (G x)_j <= tol s_j |y| (s_j = sqrt(G_jj)), and the passive set's
// Cholesky solve leaves |w_j| <= c k^1.5 eps s_j |y| inside it. By convexity
//   f(x) - f* <= w.(x* - x) <= tau |y| (2 sum_j s_j x*_j + sum_j s_j x_j),  f = x.G x/2 - b.x,
// tau = tol + c k^1.5 eps, and for non-negative columns sum_j s_j x_j <= sqrt(k) |A x| <=
// sqrt(k) |y| (cross terms >= 0; x.G x <= |y|^2 where the error is >= 0). So either solve's
// squared error (|y|^2 + 2 f) lies within 6 tau sqrt(k) |y|^2 above the optimum's, and its
// evaluation adds a rounding of at most ~4 (k + 3) eps |y|^2: the two differ by at most
// D = 6 tau sqrt(k) |y|^2 + 8 (k + 3) eps |y|^2 per channel. The incremental side is not
// evaluated as |y|^2 - 2 b.x + x.G x (O(k^2)) but as |y|^2 - b.x (O(k)): on the passive set
// (G x)_j = b_j - w_j, so the two differ by x.w <= c k^1.5 eps |y| sum_j s_j x_j <= c k^2 eps
// |y|^2, and the shorter sum rounds by at most (k + 1)(1 + sqrt(k)) eps |y|^2 (|b_j| <= s_j |y|);
// both are added to D. The bracket is 4 D on either side of the incremental value (a factor 4
// for what the bound's approximations leave out). It is not used (the value is computed
// exactly at once) when the incremental solve did not converge or left a numerically dependent
// variable out untested.
class ScreenedMove final : public ScreenedObjective {
public:
    ScreenedMove(const State& st, size_t l, const std::vector<Rgb3>& a, const CandidateSet& candidates,
                 const ColumnSource& source, size_t& estimator_calls, RefineResult& stats)
        : st_(st), l_(l), candidates_(candidates), source_(source), calls_(estimator_calls), stats_(stats),
          column_(st.sys->n3()) {
        const LeastSquaresSystem& sys = *st.sys;
        channels_ = sys.grey() ? 1 : 3;
        for (size_t q = 0; q < st.size(); ++q)
            if (q != l) others_.push_back(q);
        const size_t m = others_.size();
        std::vector<double> row(m), x(m);
        for (int c = 0; c < channels_; ++c) {
            IncrementalNnls n(kTolerance, std::sqrt(sys.yy()[size_t(c)]), m + 1);
            for (size_t i = 0; i < m; ++i) {
                const size_t o = others_[i];
                for (size_t j = 0; j < i; ++j) row[j] = st.g[o][others_[j]][size_t(c)];
                n.append(row.data(), st.g[o][o][size_t(c)], st.b[o][size_t(c)]);
                x[i] = a[o][size_t(c)];
            }
            n.set_x(x.data());
            n.solve();
            rest_.push_back(std::move(n));
        }
        work_ = rest_;
        row_.resize(m);
        const double k = double(st.size()), eps = std::numeric_limits<double>::epsilon();
        const double tau = kTolerance + 8 * std::pow(k, 1.5) * eps;
        margin_ = 4 * (6 * tau * std::sqrt(k) + 8 * (k + 3) * eps + 8 * k * k * eps + (k + 1) * (1 + std::sqrt(k)) * eps);
    }

    ScreenedValue screen(Vec3 p) override {
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !candidates_.admissible(p))
            return ScreenedValue::known(std::numeric_limits<double>::infinity());
        st_.evaluate(source_, l_, p, column_);
        ++calls_;
        const size_t id = bl_.size(), k = st_.size();
        gl_.resize((id + 1) * k);
        st_.inner_row(column_, l_, &gl_[id * k]);
        bl_.push_back(st_.weighed_rhs());
        const Rgb3* gl = &gl_[id * k];
        const LeastSquaresSystem& sys = *st_.sys;
        Rgb3 lo{}, hi{};
        bool usable = true;
        for (int c = 0; c < channels_ && usable; ++c) {
            IncrementalNnls& n = work_[size_t(c)];
            n.restore_from(rest_[size_t(c)]);  // work_ began as a copy of rest_ (appends and solves since)
            for (size_t i = 0; i < others_.size(); ++i) row_[i] = gl[others_[i]][size_t(c)];
            n.append(row_.data(), gl[l_][size_t(c)], bl_[id][size_t(c)]);
            const NnlsReport r = n.solve();
            const double yy = sys.yy()[size_t(c)], d = margin_ * yy;
            double bx = 0;
            for (size_t i = 0; i < n.size(); ++i) bx += n.b(i) * n.x(i);
            const double sq = yy - bx;
            usable = r.converged && r.blocked == 0 && std::isfinite(sq) && std::isfinite(d);
            lo[size_t(c)] = std::max(0.0, sq - d);
            hi[size_t(c)] = sq + d;
        }
        if (!usable) return ScreenedValue::known(exact(id));
        for (int c = channels_; c < 3; ++c) {
            lo[size_t(c)] = lo[0];
            hi[size_t(c)] = hi[0];
        }
        ++stats_.screened_trials;
        return {sys.relative_error(lo), sys.relative_error(hi), false, id};
    }

    // State::solve with l's row replaced: the value the unscreened simplex used, bit for bit.
    // Every other light's Gram entries and right-hand side are the same for all of this
    // simplex's points, so State::solve's Lawson-Hanson from zero is recorded once per channel
    // with l left out (NnlsFromZero) and each point resumes it where l would first enter.
    double exact(size_t id) override {
        ++stats_.exact_trials;
        const size_t k = st_.size();
        const LeastSquaresSystem& sys = *st_.sys;
        if (from_zero_.empty()) {
            full_g_.resize(size_t(channels_));
            full_b_.resize(size_t(channels_));
            from_zero_.resize(size_t(channels_));
            for (int c = 0; c < channels_; ++c) {
                std::vector<double>& G = full_g_[size_t(c)];
                std::vector<double>& bb = full_b_[size_t(c)];
                G.assign(k * k, 0.0);
                bb.assign(k, 0.0);
                for (size_t p = 0; p < k; ++p) {
                    if (p == l_) continue;
                    for (size_t q = 0; q < k; ++q)
                        if (q != l_) G[q * k + p] = st_.g[p][q][size_t(c)];
                    bb[p] = st_.b[p][size_t(c)];
                }
                from_zero_[size_t(c)].record(G.data(), bb.data(), k, l_, kTolerance, std::sqrt(sys.yy()[size_t(c)]));
            }
        }
        Rgb3 sq{};
        x_.resize(k);
        for (int c = 0; c < channels_; ++c) {
            std::vector<double>& G = full_g_[size_t(c)];
            std::vector<double>& bb = full_b_[size_t(c)];
            // State::solve's entries of l's row and column.
            const Rgb3* gl = &gl_[id * k];
            for (size_t q = 0; q < k; ++q) G[q * k + l_] = gl[q][size_t(c)];
            for (size_t p = 0; p < k; ++p)
                if (p != l_) G[l_ * k + p] = gl[p][size_t(c)];
            bb[l_] = bl_[id][size_t(c)];
            from_zero_[size_t(c)].solve(G.data(), bb.data(), x_.data());
            sq[size_t(c)] = State::squared_error(G.data(), bb.data(), x_.data(), k, sys.yy()[size_t(c)]);
        }
        for (int c = channels_; c < 3; ++c) sq[size_t(c)] = sq[0];
        return sys.relative_error(sq);
    }

private:
    static constexpr double kTolerance = kRefineTolerance;  // State::solve's
    const State& st_;
    size_t l_;
    const CandidateSet& candidates_;
    const ColumnSource& source_;
    size_t& calls_;
    RefineResult& stats_;
    std::vector<float> column_;
    int channels_ = 3;
    double margin_ = 0;
    std::vector<size_t> others_;
    std::vector<IncrementalNnls> rest_;
    std::vector<IncrementalNnls> work_;  // a trial's copy of rest_, its storage reused from trial to trial
    std::vector<double> row_;
    std::vector<Rgb3> gl_;  // per screened point (id): its Gram row (gl_[id k, id k + k)) and right-hand side
    std::vector<Rgb3> bl_;
    // exact()'s: per channel, State::solve's Gram matrix and right-hand side (l's row, column
    // and entry rewritten per point) and the recorded solve without l.
    std::vector<std::vector<double>> full_g_, full_b_;
    std::vector<NnlsFromZero> from_zero_;
    std::vector<double> x_;
};

// Recomputes light l's Gram row and right-hand side after its column changed.
void update_light(State& st, size_t l) {
    std::vector<Rgb3> row;
    st.inner_row(st.col[l], l, row);
    for (size_t q = 0; q < st.size(); ++q) st.g[l][q] = st.g[q][l] = row[q];
    st.b[l] = st.weighed_rhs();
}

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// J^T J and J^T r from each row's nonzero entries, rows in order. Most of J is zero (a light's
// columns vanish where it is shadowed or faces away, a flux column outside its channel), so this
// costs the rows' nonzero pairs instead of the dense product's n3 nv^2, and every entry is one
// sum in one fixed order (the dense product's blocking, and so its rounding, follows the
// machine's cache sizes).
void normal_equations(const RowMajorMatrix& J, const Eigen::VectorXd& r, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtr) {
    const Eigen::Index rows = J.rows(), nv = J.cols();
    JtJ = Eigen::MatrixXd::Zero(nv, nv);
    Jtr = Eigen::VectorXd::Zero(nv);
    std::vector<Eigen::Index> at;
    std::vector<double> value;
    for (Eigen::Index e = 0; e < rows; ++e) {
        at.clear();
        value.clear();
        const double* row = J.data() + e * nv;
        for (Eigen::Index i = 0; i < nv; ++i)
            if (row[i] != 0) {
                at.push_back(i);
                value.push_back(row[i]);
            }
        for (size_t u = 0; u < at.size(); ++u) {
            double* column = JtJ.data() + at[u] * nv;  // column at[u], rows >= at[u] (lower part)
            for (size_t v = u; v < at.size(); ++v) column[at[v]] += value[v] * value[u];
            Jtr[at[u]] += value[u] * r[e];
        }
    }
    for (Eigen::Index j = 0; j < nv; ++j)
        for (Eigen::Index i = j + 1; i < nv; ++i) JtJ(j, i) = JtJ(i, j);
}

// Joint Levenberg-Marquardt on all positions and fluxes. The per-light simplex is a coordinate
// descent: where lights compensate each other (two neighbours sharing a room) it crawls along
// the coupled valley, so a joint step finishes the job. Jacobian by central differences through
// the estimator (3 k x 2 calls per iteration); fluxes re-fitted by NNLS after every step
// (variable projection), so the result stays non-negative.
double joint_polish(State& st, const ColumnSource& source, const CandidateSet& candidates, float h,
                    size_t iterations, const std::vector<char>& movable, size_t& calls, const Progress& progress) {
    const size_t k = st.size(), n3 = st.sys->n3();
    // Position unknowns only for the movable lights (3 each, or 2 along a mount), then the
    // fluxes of all lights.
    const std::vector<float>& w3 = st.sys->weights3();
    const std::vector<float>& y = st.sys->target();
    std::vector<double> sw(n3);
    for (size_t e = 0; e < n3; ++e) sw[e] = std::sqrt(double(w3[e]));
    std::vector<Rgb3> a;
    double err = st.solve(a);
    double lambda = 1e-3;
    const float fd = 0.1f * h;
    std::vector<float> plus(n3), minus(n3);
    // The Jacobian's buffer, zeroed every iteration (allocated again each time, its 1-2 MB came
    // back from the system as fresh pages to fault in).
    RowMajorMatrix J;
    auto column_at = [&](size_t l, Vec3 p, std::vector<float>& out) {
        st.evaluate(source, l, p, out);
        ++calls;
    };
    for (size_t it = 0; it < iterations; ++it) {
        progress.report("refine", 0.9 + 0.1 * double(it) / double(iterations));
        std::vector<size_t> pos_of(k, size_t(-1));
        std::vector<CandidateSet::MoveFrame> frame(k);
        size_t np = 0;
        for (size_t l = 0; l < k; ++l) {
            if (!movable[l]) continue;
            frame[l] = candidates.move_frame(st.pos[l]);
            pos_of[l] = np;
            np += size_t(frame[l].dims);
        }
        const size_t nv = np + 3 * k;
        J.setZero(Eigen::Index(n3), Eigen::Index(nv));
        Eigen::VectorXd r = Eigen::VectorXd::Zero(Eigen::Index(n3));
        for (size_t e = 0; e < n3; ++e) {
            double v = y[e];
            for (size_t l = 0; l < k; ++l) v -= a[l][e % 3] * st.col[l][e];
            r[Eigen::Index(e)] = sw[e] * v;
        }
        for (size_t l = 0; l < k; ++l) {
            for (int d = 0; movable[l] && d < frame[l].dims; ++d) {
                float up[3] = {0, 0, 0}, dn[3] = {0, 0, 0};
                up[d] = fd;
                dn[d] = -fd;
                const Vec3 pp = candidates.place(frame[l], up), pm = candidates.place(frame[l], dn);
                bool okp = candidates.admissible(pp), okm = candidates.admissible(pm);
                if (!okp && !okm) continue;
                if (okp) column_at(l, pp, plus); else plus = st.col[l];
                if (okm) column_at(l, pm, minus); else minus = st.col[l];
                const double span = (okp && okm ? 2.0 : 1.0) * fd;
                for (size_t e = 0; e < n3; ++e)
                    J(Eigen::Index(e), Eigen::Index(pos_of[l] + size_t(d))) =
                        sw[e] * a[l][e % 3] * (double(plus[e]) - double(minus[e])) / span;
            }
            for (size_t e = 0; e < n3; ++e) J(Eigen::Index(e), Eigen::Index(np + 3 * l + e % 3)) = sw[e] * st.col[l][e];
        }
        Eigen::MatrixXd JtJ;
        Eigen::VectorXd Jtr;
        normal_equations(J, r, JtJ, Jtr);
        bool accepted = false;
        for (int trial = 0; trial < 8 && !accepted; ++trial) {
            Eigen::MatrixXd A = JtJ;
            for (Eigen::Index i = 0; i < A.rows(); ++i) A(i, i) += lambda * std::max(JtJ(i, i), 1e-30);
            Eigen::VectorXd delta = A.ldlt().solve(Jtr);
            State trial_state = st;
            bool ok = true;
            for (size_t l = 0; l < k && ok; ++l) {
                if (!movable[l]) continue;
                const Eigen::Index i0 = Eigen::Index(pos_of[l]);
                Vec3 step;
                for (int d = 0; d < frame[l].dims; ++d) step[d] = float(delta[i0 + d]);
                float len = length(step);
                if (!(len < 1e30f)) { ok = false; break; }
                if (len > h) step = step * (h / len);  // trust region: at most one cell per step
                if (len == 0) continue;
                // A light whose step leaves the admissible space (it rests against a wall or the
                // goal distance) takes a shorter step, or none: refusing the whole joint step for
                // one light would stall every other light with it.
                Vec3 p = frame[l].dims == 3 ? st.pos[l] + step : candidates.place(frame[l], &step.x);
                for (int half = 0; half < 4 && !candidates.admissible(p); ++half) {
                    step = step * 0.5f;
                    p = frame[l].dims == 3 ? st.pos[l] + step : candidates.place(frame[l], &step.x);
                }
                if (!candidates.admissible(p)) continue;
                trial_state.pos[l] = p;
                trial_state.candidate[l] = -1;
                column_at(l, p, trial_state.col[l]);
                trial_state.refresh_mask(l);
            }
            if (ok) {
                for (size_t l = 0; l < k; ++l)
                    if (movable[l]) update_light(trial_state, l);
                std::vector<Rgb3> ta;
                double te = trial_state.solve(ta);
                if (te < err) {
                    const double gain = (err - te) / err;
                    st = std::move(trial_state);
                    a = ta;
                    err = te;
                    lambda = std::max(1e-9, lambda / 3);
                    accepted = true;
                    if (gain < 1e-4) return err;
                    continue;
                }
            }
            lambda *= 4;
        }
        if (!accepted) break;
    }
    return err;
}

// Gram rows and right-hand sides of every light, from the columns.
void update_all(State& st) {
    const size_t k = st.size();
    st.b.resize(k);
    st.g.assign(k, std::vector<Rgb3>(k));
    // Each pair once (inner products are symmetric bit for bit).
    double v[3];
    for (size_t l = 0; l < k; ++l) {
        st.weigh(st.col[l]);
        for (size_t q = 0; q <= l; ++q) {
            if (q != l && (st.mask[q] & st.mask[l]) == 0) {
                st.g[l][q] = st.g[q][l] = {0, 0, 0};
                continue;
            }
            dot3s(st.weighted.data(), st.pattern, st.col[q].data(), v);
            st.g[l][q] = st.g[q][l] = {v[0], v[1], v[2]};
        }
        st.b[l] = st.weighed_rhs();
    }
}

State state_of(const LeastSquaresSystem& system, PlacedLights lights) {
    State st;
    st.sys = &system;
    st.pos = std::move(lights.position);
    st.candidate = std::move(lights.candidate);
    st.col = std::move(lights.column);
    st.refresh_masks();
    update_all(st);
    return st;
}

RefineResult refine_state(State st, const CandidateSet& candidates, const ColumnSource& source,
                          const RefineOptions& options, const Progress& progress);

}  // namespace

PlacedLights placed_from_grid(const LeastSquaresSystem& system, const CandidateSet& candidates,
                              const std::vector<uint32_t>& lights) {
    PlacedLights out;
    const size_t n3 = system.n3();
    for (uint32_t j : lights) out.add(candidates.positions()[j], j, std::vector<float>(system.column(j), system.column(j) + n3));
    return out;
}

double fit_placed(const LeastSquaresSystem& system, const PlacedLights& lights, std::vector<Rgb3>& a) {
    State st = state_of(system, lights);
    return st.solve(a);
}

std::vector<double> removal_errors(const LeastSquaresSystem& system, const PlacedLights& lights) {
    const State st = state_of(system, lights);
    std::vector<double> out;
    for (size_t l = 0; l < st.size(); ++l) {
        State w;
        w.sys = st.sys;
        for (size_t p = 0; p < st.size(); ++p) {
            if (p == l) continue;
            w.pos.push_back(st.pos[p]);
            w.b.push_back(st.b[p]);
            w.g.emplace_back();
            for (size_t q = 0; q < st.size(); ++q)
                if (q != l) w.g.back().push_back(st.g[p][q]);
        }
        std::vector<Rgb3> a;
        out.push_back(w.solve(a));
    }
    return out;
}

RefineResult refine_placed(LeastSquaresSystem& system, const CandidateSet& candidates, const ColumnSource& source,
                           PlacedLights start, const RefineOptions& options, const Progress& progress) {
    return refine_state(state_of(system, std::move(start)), candidates, source, options, progress);
}

RefineResult refine_positions(LeastSquaresSystem& system, const CandidateSet& candidates,
                              const ColumnSource& source, const LightConfiguration& start,
                              const RefineOptions& options, const Progress& progress) {
    State st;
    st.sys = &system;
    const size_t k = start.lights.size(), n3 = system.n3();
    for (uint32_t j : start.lights) {
        st.pos.push_back(candidates.positions()[j]);
        st.candidate.push_back(j);
        st.col.emplace_back(system.column(j), system.column(j) + n3);
    }
    st.refresh_masks();
    st.b.resize(k);
    st.g.assign(k, std::vector<Rgb3>(k));
    for (size_t p = 0; p < k; ++p) {
        st.b[p] = system.b(start.lights[p]);
        for (size_t q = 0; q < k; ++q) st.g[p][q] = system.gram(start.lights[p], start.lights[q]);
    }
    return refine_state(std::move(st), candidates, source, options, progress);
}

namespace {

// The addend columns of RefineOptions, checked against the lights, into the state.
void set_addend(State& st, const RefineOptions& options) {
    if (options.addend.empty()) return;
    const size_t k = st.size(), n3 = st.sys->n3();
    if (options.addend.size() != k)
        throw Error("refine: " + std::to_string(options.addend.size()) + " addend columns for " +
                    std::to_string(k) + " lights");
    for (const auto& c : options.addend)
        if (!c.empty() && c.size() != n3) throw Error("refine: an addend column has the wrong length");
    st.addend = options.addend;
}

// The length scale of the moves: the grid's cell, or a 50th of the domain without a grid.
float move_scale(const CandidateSet& candidates) {
    float h = candidates.cell_size();
    if (!(h > 0)) {
        Vec3 e = candidates.domain().extent();
        h = std::max({e.x, e.y, e.z}) / 50.0f;
    }
    return h;
}

// The light-by-light simplex sweeps; returns the error after them (a: the fluxes).
double sweep_lights(State& st, const CandidateSet& candidates, const ColumnSource& source,
                    const RefineOptions& options, const std::vector<char>& movable, float h, double current,
                    std::vector<Rgb3>& a, RefineResult& out, const Progress& progress) {
    const size_t k = st.size();
    std::vector<float> column(st.sys->n3());
    auto evaluate = [&](size_t l, Vec3 p, std::vector<Rgb3>& gl, Rgb3& bl) -> double {
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !candidates.admissible(p))
            return std::numeric_limits<double>::infinity();
        st.evaluate(source, l, p, column);
        ++out.estimator_calls;
        st.inner_row(column, l, gl);
        bl = st.weighed_rhs();
        std::vector<Rgb3> tmp;
        return st.solve(tmp, l, &gl, &bl);
    };
    const size_t total_steps = std::max<size_t>(1, options.sweeps * k);
    for (size_t sweep = 0; sweep < options.sweeps && k > 0; ++sweep) {
        const double before = current;
        // Hard shadows make the error jump as a light crosses a shadow edge, so one simplex
        // settles on a ledge; each sweep restarts with a simplex half the size of the last.
        const float step = sweep == 0 ? 2 * h : h / float(1u << std::min<size_t>(sweep - 1, 4));
        for (size_t l = 0; l < k; ++l) {
            if (!movable[l]) continue;
            progress.report("refine", double(sweep * k + l) / double(total_steps));
            // Simplex: the light and three points one cell away along the axes (mirrored when
            // the first choice is not admissible).
            std::vector<Rgb3> gl;
            Rgb3 bl;
            LightMove move;
            if (options.screen) {
                ScreenedMove screened(st, l, a, candidates, source, out.estimator_calls, out);
                move = simplex_move(candidates, st.pos[l], current, step, options.evaluations_per_light, screened);
            } else {
                move = simplex_move(candidates, st.pos[l], current, step, options.evaluations_per_light,
                                    [&](Vec3 p) { return evaluate(l, p, gl, bl); });
            }
            if (move.nm.value < current) {
                Vec3 p = move.best;
                st.evaluate(source, l, p, column);
                ++out.estimator_calls;
                st.pos[l] = p;
                st.candidate[l] = -1;
                st.col[l] = column;
                st.refresh_mask(l);
                update_light(st, l);
                current = st.solve(a);
            }
        }
        out.sweep_errors.push_back(current);
        if (sweep >= 2 && before - current <= options.min_sweep_gain * before) break;
    }
    return current;
}

// A light left with a negligible share of the flux (< 1 % of the mean) is a fitting artefact:
// dropped while the error rises by at most 0.1 percentage points without it. Returns the error.
double drop_weak_lights(State& st, std::vector<Rgb3>& a, double current) {
    for (;;) {
        const size_t n = st.size();
        if (n <= 1) break;
        double total = 0;
        size_t weakest = 0;
        double weakest_flux = INFINITY;
        for (size_t p = 0; p < n; ++p) {
            double f = a[p][0] + a[p][1] + a[p][2];
            total += f;
            if (f < weakest_flux) {
                weakest_flux = f;
                weakest = p;
            }
        }
        if (!(weakest_flux < 0.01 * total / double(n))) break;
        State without = st;
        without.pos.erase(without.pos.begin() + std::ptrdiff_t(weakest));
        without.candidate.erase(without.candidate.begin() + std::ptrdiff_t(weakest));
        without.col.erase(without.col.begin() + std::ptrdiff_t(weakest));
        without.mask.erase(without.mask.begin() + std::ptrdiff_t(weakest));
        if (weakest < without.addend.size())
            without.addend.erase(without.addend.begin() + std::ptrdiff_t(weakest));
        without.b.erase(without.b.begin() + std::ptrdiff_t(weakest));
        without.g.erase(without.g.begin() + std::ptrdiff_t(weakest));
        for (auto& row : without.g) row.erase(row.begin() + std::ptrdiff_t(weakest));
        std::vector<Rgb3> wa;
        double we = without.solve(wa);
        if (we > current + 0.1) break;
        st = std::move(without);
        a = wa;
        current = we;
    }
    return current;
}

// The lights with a flux (above 1e-9 of the largest) into the result, with their columns.
void collect_lights(const State& st, const std::vector<Rgb3>& a, RefineResult& out) {
    double amax = 0;
    for (auto& x : a) amax = std::max({amax, x[0], x[1], x[2]});
    for (size_t p = 0; p < st.size(); ++p) {
        if (!(std::max({a[p][0], a[p][1], a[p][2]}) > 1e-9 * amax)) continue;
        Light light;
        light.position = st.pos[p];
        light.flux = Rgb(float(a[p][0]), float(a[p][1]), float(a[p][2]));
        light.candidate = st.candidate[p];
        out.lights.push_back(light);
        out.placed.add(st.pos[p], st.candidate[p], st.col[p]);
        out.flux.push_back(a[p]);
    }
}

RefineResult refine_state(State st, const CandidateSet& candidates, const ColumnSource& source,
                          const RefineOptions& options, const Progress& progress) {
    RefineResult out;
    const size_t k = st.size();
    set_addend(st, options);
    st.cache = options.columns;
    std::vector<Rgb3> a;
    double current = st.solve(a);
    const float h = move_scale(candidates);
    std::vector<char> movable(k, options.movable.empty() ? 1 : 0);
    for (size_t l : options.movable)
        if (l < k) movable[l] = 1;
    current = sweep_lights(st, candidates, source, options, movable, h, current, a, out, progress);
    if (k > 0 && options.joint_iterations > 0) {
        // Each joint step costs 6 k estimator calls; large configurations get fewer steps.
        size_t moving = 0;
        for (char m : movable) moving += m != 0;
        const size_t steps = moving <= 32 ? options.joint_iterations : std::max<size_t>(1, options.joint_iterations / 3);
        current = joint_polish(st, source, candidates, h, steps, movable, out.estimator_calls, progress);
        out.sweep_errors.push_back(current);
    }
    current = st.solve(a);
    out.error = drop_weak_lights(st, a, current);
    collect_lights(st, a, out);
    progress.report("refine", 1.0);
    return out;
}

}  // namespace

}  // namespace ilp::solver
