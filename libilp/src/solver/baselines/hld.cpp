// hld: Lin, Huang, Ho, Chen, Chuang, "Interactive lighting design with hierarchical light
// representation", CGF 32(4), 2013, as the coverage paper describes it (§2: "iteratively spread
// unit-intensity lights in a volume grid, optimize their intensity using a constrained linear least
// squares solver and prune lights with low contribution. Using the remaining lights, they build a
// light hierarchy top to bottom, by splitting the sparse cells that are occupied by these light
// sources. Finally, they traverse the hierarchy, optimizing each cut using a non-linear least
// squares method [Nelder-Mead], aiming to minimize the number of lights"; §4: weak-light threshold
// 1-5 %, 5 % for the office comparison, improvement threshold 1.1).
//
// Three stages, each a choice where the description leaves one open (the "why" is in place):
//  1. Coarse-to-fine sampling. Level L is a grid of cells 2^L fine cells wide (L chosen so the
//     coarsest grid has about 100 or more occupied cells); a cell exists where at least one fine
//     candidate lies, so the coarse grids cover the same free space as the fine one. A cell's
//     light sits at the cell centre, evaluated through the estimator, unless the centre is not
//     admissible (inside geometry, outside the domain) or nearer the goal than any fine candidate
//     is; then it takes the cell's fine candidate nearest the centre. NNLS over the level's
//     lights; a light is weak when the irradiance it delivers (weighted sum over sensors and
//     channels) is below weak_threshold of what all the level's lights deliver together; the
//     survivors' cells are split into their (up to 8) children for the next level, down to the
//     fine candidates. "Of the total" rather than "of the strongest light" because it is what
//     the coverage paper's numbers imply: at 5 % at most 20 lights can survive a level, and
//     its HLD runs at 5 % ended with 11 and 16 lights, those at 1-5 % with 24-52; it is also
//     what makes HLD "avoid placing light sources in small areas" (§4): a small room's share
//     of the goal, split among the coarse lights that serve it, falls below the threshold.
//     This is the under-sampling the coverage paper criticises: a small room that no coarse
//     light serves well is pruned early and never revisited.
//  2. Hierarchy. An octree built top-down over the fine survivors (root: their bounding cube;
//     a node splits into its occupied octants, single-child chains collapsed). A node's light is
//     the flux-weighted centroid of its survivors (flux from an NNLS re-fit of the survivors),
//     placed like a coarse cell's light.
//  3. Traversal. Cut t+1 replaces every inner node of cut t by its children (a whole octree
//     level per step; splitting one node at a time would rarely improve by 10 % and stop at
//     once). Each cut's light positions are optimised by Nelder-Mead with a nested NNLS on the
//     fluxes, contributions re-evaluated through the estimator at every step. A joint simplex
//     over 3k coordinates needs 3k+1 evaluations just to start and stalls beyond ~10 dimensions,
//     so the simplex runs light by light (3-D, `sweeps` passes), like the coverage refinement.
//     The traversal stops when error(best cut) / error(cut) < improvement_ratio for
//     improv_patience cuts in a row (the coverage solver's patience) and keeps the best cut.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "ilp/error.hpp"
#include "solver/baselines/baselines.hpp"
#include "solver/kernels.hpp"
#include "solver/nelder_mead.hpp"
#include "solver/nnls.hpp"

namespace ilp::solver::baselines {

namespace {

using Clock = std::chrono::steady_clock;
using Index3 = std::array<int64_t, 3>;

double since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Where a light goes: a fine candidate (its column is in the matrix) or a free point.
struct Placement {
    Vec3 position;
    int64_t candidate = -1;
};

class Context {
public:
    Context(const SensorSet& sensors, const CandidateSet& candidates, const ContributionMatrix& matrix,
            const ColumnSource& source, LeastSquaresSystem& system)
        : sensors_(sensors), candidates_(candidates), matrix_(matrix), source_(source), system_(system) {
        const auto& pos = candidates.positions();
        h_ = candidates.cell_size();
        Bounds b;
        for (const Vec3& p : pos) b.extend(p);
        if (!(h_ > 0)) {
            // An explicit candidate list: take the spacing of a regular grid with as many cells.
            Vec3 e = b.extent();
            double vol = std::max(1e-12, double(e.x) * e.y * e.z);
            h_ = float(std::cbrt(vol / double(pos.size())));
            if (!(h_ > 0)) h_ = std::max({e.x, e.y, e.z, 1e-3f}) / 10.0f;
        }
        lo_ = b.lo;
        index_.resize(pos.size());
        for (size_t j = 0; j < pos.size(); ++j)
            for (int a = 0; a < 3; ++a) index_[j][a] = std::llround((pos[j][a] - lo_[a]) / h_);
        // Fine candidates were filtered to keep away from the goal (CandidateOptions::
        // min_distance_goal); free points must keep as far, or HLD would win lights the coverage
        // solver was denied. The bound is measured, since the option itself is not passed here.
        min_goal_distance_ = std::numeric_limits<float>::infinity();
        for (const Vec3& p : pos) min_goal_distance_ = std::min(min_goal_distance_, goal_distance(p));
        min_goal_distance_ *= 0.999f;
    }

    float h() const { return h_; }
    const Index3& index(size_t j) const { return index_[j]; }
    Vec3 cell_centre(const Index3& key, int level) const {
        const float s = h_ * float(int64_t(1) << level);
        Vec3 c;
        for (int a = 0; a < 3; ++a) c[a] = lo_[a] - 0.5f * h_ + (float(key[a]) + 0.5f) * s;
        return c;
    }

    float goal_distance(Vec3 p) const {
        float best = std::numeric_limits<float>::infinity();
        for (const Sensor& s : sensors_) {
            Vec3 d = s.position - p;
            best = std::min(best, dot(d, d));
        }
        return std::sqrt(best);
    }

    // `preferred` when a light may hang there, else the member candidate nearest to it.
    Placement place(Vec3 preferred, const std::vector<uint32_t>& members) const {
        if (candidates_.admissible(preferred) && goal_distance(preferred) >= min_goal_distance_)
            return {preferred, -1};
        const auto& pos = candidates_.positions();
        uint32_t best = members.front();
        float bd = std::numeric_limits<float>::infinity();
        for (uint32_t j : members) {
            Vec3 d = pos[j] - preferred;
            float dd = dot(d, d);
            if (dd < bd) { bd = dd; best = j; }
        }
        return {pos[best], int64_t(best)};
    }

    // Columns of `lights` into `out` (3 N_s floats each): matrix columns for candidates, one
    // batched estimator call per 256 free points.
    void columns(const std::vector<Placement>& lights, std::vector<float*> out) {
        const size_t n3 = 3 * sensors_.size();
        std::vector<Vec3> free_pos;
        std::vector<size_t> free_at;
        for (size_t l = 0; l < lights.size(); ++l) {
            if (lights[l].candidate >= 0) {
                const float* c = matrix_.column(size_t(lights[l].candidate));
                std::copy(c, c + n3, out[l]);
            } else {
                free_pos.push_back(lights[l].position);
                free_at.push_back(l);
            }
        }
        std::vector<float> buf;
        for (size_t b = 0; b < free_pos.size(); b += 256) {
            const size_t n = std::min<size_t>(256, free_pos.size() - b);
            buf.resize(n * n3);
            source_.columns(&free_pos[b], n, buf.data());
            estimator_calls_ += 1;
            for (size_t l = 0; l < n; ++l) std::copy(&buf[l * n3], &buf[(l + 1) * n3], out[free_at[b + l]]);
        }
    }
    void column(Vec3 p, float* out) {
        source_.columns(&p, 1, out);
        ++estimator_calls_;
    }

    LeastSquaresSystem& system() { return system_; }
    const CandidateSet& candidates() const { return candidates_; }
    const SensorSet& sensors() const { return sensors_; }
    size_t estimator_calls() const { return estimator_calls_; }

private:
    const SensorSet& sensors_;
    const CandidateSet& candidates_;
    const ContributionMatrix& matrix_;
    const ColumnSource& source_;
    LeastSquaresSystem& system_;
    float h_ = 0;
    Vec3 lo_;
    std::vector<Index3> index_;
    float min_goal_distance_ = 0;
    size_t estimator_calls_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Stage 1: coarse-to-fine sampling.

struct LevelStats {
    int level;
    size_t lights, kept;
    double error;
};

struct Survivors {
    std::vector<uint32_t> candidates;  // fine candidates that survived every level
    std::vector<LevelStats> levels;
};

int auto_levels(size_t n) {
    int l = 1;
    while (l < 4 && double(n) / std::pow(8.0, l + 1) >= 100.0) ++l;
    return l;
}

Survivors coarse_to_fine(Context& ctx, int top_level, double weak, bool of_total, unsigned threads,
                         const Progress& progress) {
    Survivors out;
    const size_t nc = ctx.candidates().size(), ns = ctx.sensors().size(), n3 = 3 * ns;
    const std::vector<float>& w3 = ctx.system().weights3();
    std::vector<uint32_t> active(nc);
    for (size_t j = 0; j < nc; ++j) active[j] = uint32_t(j);

    for (int m = top_level; m >= 0; --m) {
        progress.check();
        // The level's cells (ordered by index, so the result never depends on hashing) and the
        // fine candidates in each.
        std::map<Index3, std::vector<uint32_t>> cells;
        for (uint32_t j : active) {
            Index3 k = ctx.index(j);
            for (auto& v : k) v >>= m;  // indices are >= 0: a shift is the parent cell
            cells[k].push_back(j);
        }
        std::vector<Placement> lights;
        std::vector<const std::vector<uint32_t>*> members;
        for (const auto& [key, mem] : cells) {
            if (m == 0) {
                for (uint32_t j : mem) {
                    lights.push_back({ctx.candidates().positions()[j], int64_t(j)});
                    members.push_back(nullptr);
                }
            } else {
                lights.push_back(ctx.place(ctx.cell_centre(key, m), mem));
                members.push_back(&mem);
            }
        }
        ContributionMatrix level(lights.size(), ns);
        std::vector<float*> cols(lights.size());
        for (size_t l = 0; l < lights.size(); ++l) cols[l] = level.column(l);
        ctx.columns(lights, cols);

        LeastSquaresSystem sys(level, ctx.sensors(), threads);
        const SparseSolution sol = nnls_all(sys, {});
        // Delivered irradiance of each light, weighted like the objective.
        std::vector<double> strength(sol.index.size(), 0.0);
        double strongest = 0, total = 0;
        for (size_t p = 0; p < sol.index.size(); ++p) {
            const float* c = level.column(sol.index[p]);
            double s = 0;
            for (size_t e = 0; e < n3; ++e) s += sol.a[p][e % 3] * double(c[e]) * w3[e];
            strength[p] = s;
            strongest = std::max(strongest, s);
            total += s;
        }
        const double bar = weak * (of_total ? total : strongest);
        std::vector<uint32_t> kept;
        for (size_t p = 0; p < sol.index.size(); ++p)
            if (strength[p] > 0 && strength[p] >= bar) kept.push_back(sol.index[p]);
        // A goal spread over many lights (a uniform floor) can leave every light below a share
        // of the total; the method then goes on with the strongest one rather than with none.
        if (kept.empty() && strongest > 0)
            for (size_t p = 0; p < sol.index.size(); ++p)
                if (strength[p] == strongest) {
                    kept.push_back(sol.index[p]);
                    break;
                }

        const std::vector<float> r = sys.residual(sol.index, sol.a);
        double num = 0;
        for (size_t e = 0; e < n3; ++e) num += double(w3[e]) * r[e] * r[e];
        const Rgb3& yy = sys.yy();
        out.levels.push_back({m, lights.size(), kept.size(), 100.0 * std::sqrt(num / (yy[0] + yy[1] + yy[2]))});
        progress.report("hld sampling", double(top_level - m + 1) / double(top_level + 1));

        active.clear();
        if (m == 0) {
            for (uint32_t l : kept) active.push_back(uint32_t(lights[l].candidate));
        } else {
            for (uint32_t l : kept) active.insert(active.end(), members[l]->begin(), members[l]->end());
        }
        std::sort(active.begin(), active.end());
        if (active.empty()) break;
    }
    out.candidates = active;
    return out;
}

// ---------------------------------------------------------------------------------------------
// Stage 2: the octree over the survivors.

struct Node {
    Vec3 lo;
    float edge = 0;
    std::vector<uint32_t> members;  // candidate indices
    std::vector<size_t> children;
};

std::vector<Node> build_octree(const CandidateSet& candidates, const std::vector<uint32_t>& survivors, float h) {
    std::vector<Node> nodes(1);
    Bounds b;
    for (uint32_t j : survivors) b.extend(candidates.positions()[j]);
    Vec3 e = b.extent();
    nodes[0].lo = b.lo;
    nodes[0].edge = std::max({e.x, e.y, e.z}) * 1.0001f + 1e-3f * h;
    nodes[0].members = survivors;
    for (size_t n = 0; n < nodes.size(); ++n) {
        if (nodes[n].members.size() <= 1 || nodes[n].edge < 1e-3f * h) continue;
        const float half = 0.5f * nodes[n].edge;
        std::array<std::vector<uint32_t>, 8> oct;
        for (uint32_t j : nodes[n].members) {
            const Vec3 p = candidates.positions()[j];
            int o = 0;
            for (int a = 0; a < 3; ++a)
                if (p[a] >= nodes[n].lo[a] + half) o |= 1 << a;
            oct[size_t(o)].push_back(j);
        }
        for (int o = 0; o < 8; ++o) {
            if (oct[size_t(o)].empty()) continue;
            Node c;
            c.lo = nodes[n].lo;
            for (int a = 0; a < 3; ++a)
                if (o & (1 << a)) c.lo[a] += half;
            c.edge = half;
            c.members = std::move(oct[size_t(o)]);
            nodes[n].children.push_back(nodes.size());
            nodes.push_back(std::move(c));  // may reallocate: index, never hold references
        }
    }
    return nodes;
}

size_t descend(const std::vector<Node>& nodes, size_t n) {
    while (nodes[n].children.size() == 1) n = nodes[n].children[0];
    return n;
}

// ---------------------------------------------------------------------------------------------
// Stage 3: optimising one cut.

class CutState {
public:
    CutState(Context& ctx, std::vector<Placement> lights) : ctx_(&ctx), lights_(std::move(lights)) {
        const size_t k = lights_.size(), n3 = ctx.system().n3();
        col_.assign(k, std::vector<float>(n3));
        std::vector<float*> out(k);
        for (size_t l = 0; l < k; ++l) out[l] = col_[l].data();
        ctx.columns(lights_, out);
        g_.assign(k, std::vector<Rgb3>(k));
        b_.resize(k);
        for (size_t l = 0; l < k; ++l) refresh(l);
        a_.assign(k, Rgb3{0, 0, 0});
        error_ = solve(a_);
    }

    size_t size() const { return lights_.size(); }
    double error() const { return error_; }
    const std::vector<Placement>& lights() const { return lights_; }
    const std::vector<Rgb3>& flux() const { return a_; }

    // Error (%) with light l moved to p (+inf where it may not go); the state is unchanged.
    double try_move(size_t l, Vec3 p, std::vector<float>& scratch) {
        if (!ctx_->candidates().admissible(p)) return std::numeric_limits<double>::infinity();
        scratch.resize(ctx_->system().n3());
        ctx_->column(p, scratch.data());
        std::vector<Rgb3> gl(size());
        for (size_t q = 0; q < size(); ++q) gl[q] = inner(scratch, q == l ? scratch : col_[q]);
        const Rgb3 bl = rhs(scratch);
        std::vector<Rgb3> a = a_;
        return solve(a, l, &gl, &bl);
    }
    void move(size_t l, Vec3 p, const std::vector<float>& column) {
        lights_[l] = {p, -1};
        col_[l] = column;
        refresh(l);
        error_ = solve(a_);
    }

private:
    Rgb3 inner(const std::vector<float>& x, const std::vector<float>& y) const {
        double v[3];
        dot3d(x.data(), y.data(), ctx_->system().weights3().data(), x.size(), v);
        return {v[0], v[1], v[2]};
    }
    Rgb3 rhs(const std::vector<float>& x) const {
        double v[3];
        dot3d(x.data(), ctx_->system().target().data(), ctx_->system().weights3().data(), x.size(), v);
        return {v[0], v[1], v[2]};
    }
    void refresh(size_t l) {
        for (size_t q = 0; q < size(); ++q) g_[l][q] = g_[q][l] = inner(col_[l], col_[q]);
        b_[l] = rhs(col_[l]);
    }
    // NNLS per channel on the cut's Gram (light l's row replaced when gl is given), warm-started
    // from `a`, which receives the solution.
    double solve(std::vector<Rgb3>& a, size_t l = size_t(-1), const std::vector<Rgb3>* gl = nullptr,
                 const Rgb3* bl = nullptr) const {
        const size_t k = size();
        const LeastSquaresSystem& sys = ctx_->system();
        std::vector<double> G(k * k), bb(k), x(k);
        Rgb3 sq{};
        for (int c = 0; c < 3; ++c) {
            for (size_t p = 0; p < k; ++p) {
                for (size_t q = 0; q < k; ++q)
                    G[q * k + p] = (gl && p == l) ? (*gl)[q][c] : (gl && q == l) ? (*gl)[p][c] : g_[p][q][c];
                bb[p] = (bl && p == l) ? (*bl)[c] : b_[p][c];
                x[p] = a[p][c];
            }
            nnls_gram(G.data(), bb.data(), k, x.data(), 1e-10, std::sqrt(sys.yy()[c]));
            double e = sys.yy()[c];
            for (size_t p = 0; p < k; ++p) {
                a[p][c] = x[p];
                double gx = 0;
                for (size_t q = 0; q < k; ++q) gx += G[q * k + p] * x[q];
                e += x[p] * (gx - 2 * bb[p]);
            }
            sq[c] = std::max(0.0, e);
        }
        return sys.relative_error(sq);
    }

    Context* ctx_;
    std::vector<Placement> lights_;
    std::vector<std::vector<float>> col_;
    std::vector<std::vector<Rgb3>> g_;
    std::vector<Rgb3> b_;
    std::vector<Rgb3> a_;
    double error_ = 0;
};

// Nelder-Mead on one light's position, starting from a right-angled simplex of edge `step`.
void simplex_light(CutState& st, size_t l, float step, size_t budget, std::vector<float>& scratch,
                   const CandidateSet& candidates) {
    const LightMove m = simplex_move(candidates, st.lights()[l].position, st.error(), step, budget,
                                     [&](Vec3 p) { return st.try_move(l, p, scratch); });
    if (m.nm.index != 0 && m.nm.value < st.error()) {
        st.try_move(l, m.best, scratch);  // scratch <- the winner's column
        st.move(l, m.best, scratch);
    }
}

std::vector<Light> lights_of(const CutState& st) {
    std::vector<Light> out;
    for (size_t l = 0; l < st.size(); ++l) {
        const Rgb3& a = st.flux()[l];
        if (!(a[0] > 0 || a[1] > 0 || a[2] > 0)) continue;
        Light light;
        light.position = st.lights()[l].position;
        light.flux = Rgb(float(a[0]), float(a[1]), float(a[2]));
        light.candidate = st.lights()[l].candidate;
        out.push_back(light);
    }
    return out;
}

}  // namespace

LightDesign solve_hld(const SensorSet& sensors, const CandidateSet& candidates,
                      const ContributionMatrix& contributions, const ColumnSource& source,
                      const SolveOptions& options, const Progress& progress, const HldOptions& hld) {
    const auto t0 = Clock::now();
    check_baseline_inputs("hld", sensors, candidates, contributions, options);
    if (options.exact_lights > 0)
        throw Error("solve (hld): the light count of Lin et al.'s method follows the hierarchy's cuts; "
                    "exact_lights is not supported (use max_lights to bound it)");
    if (!(hld.weak_threshold >= 0 && hld.weak_threshold < 1))
        throw Error("solve (hld): weak_threshold must be in [0, 1), got " + format_number(hld.weak_threshold));
    if (!(hld.improvement_ratio >= 1))
        throw Error("solve (hld): improvement_ratio must be >= 1, got " + format_number(hld.improvement_ratio));
    LightDesign design = start_design("hld", sensors, candidates, source, options);

    LeastSquaresSystem system(contributions, sensors, options.threads, progress);
    Context ctx(sensors, candidates, contributions, source, system);
    const int top = hld.levels > 0 ? int(std::min<size_t>(hld.levels, 12)) : auto_levels(candidates.size());

    // 1. Coarse to fine.
    Survivors surv = coarse_to_fine(ctx, top, hld.weak_threshold, hld.weak_of_total, options.threads, progress);
    if (surv.candidates.empty())
        throw Error("solve (hld): NNLS at the coarsest level found no light that brings the result closer to the goal");
    const double t_sampling = since(t0);
    const auto t1 = Clock::now();

    // 2. Hierarchy, with flux weights from a re-fit of the survivors alone.
    const LightConfiguration fitted = fit_configuration(system, surv.candidates);
    std::vector<double> weight(candidates.size(), 0.0);
    for (size_t p = 0; p < fitted.lights.size(); ++p)
        weight[fitted.lights[p]] = fitted.a[p][0] + fitted.a[p][1] + fitted.a[p][2];
    const std::vector<Node> nodes = build_octree(candidates, surv.candidates, ctx.h());
    auto representative = [&](size_t n) -> Placement {
        const Node& node = nodes[n];
        if (node.members.size() == 1) return {candidates.positions()[node.members[0]], int64_t(node.members[0])};
        double wsum = 0;
        std::array<double, 3> c{0, 0, 0};
        for (uint32_t j : node.members) {
            const double w = std::max(weight[j], 1e-30);  // a zero-flux survivor still locates its node
            wsum += w;
            for (int a = 0; a < 3; ++a) c[size_t(a)] += w * candidates.positions()[j][a];
        }
        return ctx.place(Vec3(float(c[0] / wsum), float(c[1] / wsum), float(c[2] / wsum)), node.members);
    };
    const double t_hierarchy = since(t1);
    const auto t2 = Clock::now();

    // 3. Top-down traversal.
    std::vector<size_t> cut = {descend(nodes, 0)};
    std::vector<Light> chosen;
    double chosen_error = std::numeric_limits<double>::infinity();
    size_t cut_index = 0;
    // The coverage solver's patience: improv_patience cuts in a row that each fall short of the
    // improvement ratio (against the best cut so far) end the traversal; the best cut is kept.
    const size_t patience = std::max<size_t>(1, options.improv_patience);
    size_t misses = 0;
    std::vector<float> scratch;
    while (true) {
        progress.check();
        if (options.max_lights > 0 && cut.size() > options.max_lights && !chosen.empty()) break;
        std::vector<Placement> reps;
        float coarse_edge = 0;
        for (size_t n : cut) {
            reps.push_back(representative(n));
            coarse_edge = std::max(coarse_edge, nodes[n].edge);
        }
        CutState st(ctx, reps);
        CutRecord record;
        record.light_count = st.size();
        record.tree_error = st.error();
        record.lights = lights_of(st);
        const size_t k = st.size();
        const size_t per_light = std::max<size_t>(8, std::min(hld.evaluations_per_light, hld.evaluations_per_cut / std::max<size_t>(k, 1)));
        for (size_t sweep = 0; sweep < hld.sweeps; ++sweep)
            for (size_t l = 0; l < k; ++l) {
                // A light standing for a large node may have far to go: start its simplex at a
                // quarter of the node's edge, never below two fine cells.
                const float step = std::max(2 * ctx.h(), 0.25f * nodes[cut[l]].edge) / float(1u << std::min<size_t>(sweep, 4));
                simplex_light(st, l, step, per_light, scratch, candidates);
                progress.report("hld cuts", std::min(0.99, 0.1 * double(cut_index) + 0.1 * double(l) / double(k)));
            }
        record.annealed_error = st.error();
        record.annealed_lights = lights_of(st);
        design.cuts.push_back(record);
        const double err = st.error();
        if (chosen.empty() || chosen_error / std::max(err, 1e-12) >= hld.improvement_ratio) {
            chosen = record.annealed_lights;
            chosen_error = err;
            misses = 0;
            if (err <= 0) break;
        } else if (++misses >= patience) {
            break;
        }

        std::vector<size_t> next;
        for (size_t n : cut) {
            if (nodes[n].children.empty()) {
                next.push_back(n);
                continue;
            }
            for (size_t c : nodes[n].children) next.push_back(descend(nodes, c));
        }
        if (next.size() == cut.size()) break;  // every node is a leaf: the finest cut was optimised
        cut = std::move(next);
        ++cut_index;
    }
    const double t_cuts = since(t2);
    if (chosen.empty()) throw Error("solve (hld): every cut lost all its lights (zero flux everywhere)");

    design.lights = chosen;
    design.initial_light_count = surv.candidates.size();
    design.error_before_refine = chosen_error;
    design.options.emplace_back("weak_threshold", format_number(hld.weak_threshold));
    design.options.emplace_back("weak_of", hld.weak_of_total ? "total" : "strongest");
    design.options.emplace_back("improvement_ratio", format_number(hld.improvement_ratio));
    design.options.emplace_back("levels", std::to_string(top));
    for (const LevelStats& s : surv.levels)
        design.options.emplace_back("level " + std::to_string(s.level),
                                    std::to_string(s.lights) + " lights, " + std::to_string(s.kept) + " kept, NNLS error " +
                                        format_number(std::round(s.error * 100) / 100) + " %");
    design.options.emplace_back("estimator_calls", std::to_string(ctx.estimator_calls()));
    const auto t3 = Clock::now();
    design.error = design_error(sensors, design.lights, source);
    design.timings = {{"sampling", t_sampling}, {"hierarchy", t_hierarchy}, {"cut optimisation", t_cuts},
                      {"error check", since(t3)}, {"total", since(t0)}};
    return design;
}

}  // namespace ilp::solver::baselines
