// solve_luminaires(): the coverage method with luminaires as candidates. Every luminaire type
// gets its own candidate set (on its mount) and contribution columns through its profile and
// aim; one type runs the whole coverage pipeline (solve()) through a view of the estimator that
// emits as that type; several types share one pool of candidates for the discrete stages, so
// the cut search chooses each light's type, and are then refined type by type along their
// mounts, with a type swap per light judged on the error. Last, the fluxes are fitted within
// the rated bounds (0 <= flux <= flux_max; a light below flux_min is held at it or switched off,
// whichever leaves the smaller error, and the rest re-fitted) and max_count is enforced.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "solver/bounded_nnls.hpp"
#include "solver/type_emission_view.hpp"
#include "solver/kernels.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/nelder_mead.hpp"
#include "solver/refine.hpp"

namespace ilp {

namespace {

using solver::TypeEmissionView;

// A light of a luminaire design while it is being solved.
struct TypedLight {
    Vec3 position;
    uint32_t type = 0;
    int64_t candidate = -1;
    std::vector<float> column;  // unit-flux irradiance, 3 N_s interleaved
};

struct RatedFit {
    std::vector<solver::Rgb3> flux;
    double error = std::numeric_limits<double>::infinity();  // %, as design_error
};

// The rated least-squares problem of a set of lights, kept as Gram matrices per channel so that
// moving one light costs one row (k inner products), and switching one off is a bound of 0.
struct RatedGram {
    size_t k = 0;
    std::array<std::vector<double>, 3> G, b;
    std::array<double, 3> yy{};
    std::vector<double> upper;
    std::vector<double> lower;  // a light held on at least this (flux_min), or empty: all 0
};

double weighted_dot(const float* u, const float* v, const SensorSet& sensors, size_t c) {
    double s = 0;
    for (size_t i = 0; i < sensors.size(); ++i) s += double(sensors[i].weight) * double(u[3 * i + c]) * v[3 * i + c];
    return s;
}

double weighted_target_dot(const float* u, const SensorSet& sensors, size_t c) {
    double s = 0;
    for (size_t i = 0; i < sensors.size(); ++i)
        s += double(sensors[i].weight) * double(u[3 * i + c]) * sensors[i].target[int(c)];
    return s;
}

RatedGram rated_gram(const std::vector<TypedLight>& lights, const std::vector<Luminaire>& types,
                     const SensorSet& sensors) {
    RatedGram g;
    const size_t k = g.k = lights.size();
    for (size_t p = 0; p < k; ++p) g.upper.push_back(types[lights[p].type].flux_max);
    for (size_t c = 0; c < 3; ++c) {
        g.G[c].assign(k * k, 0.0);
        g.b[c].assign(k, 0.0);
        for (const Sensor& s : sensors) g.yy[c] += double(s.weight) * double(s.target[int(c)]) * s.target[int(c)];
        for (size_t p = 0; p < k; ++p) {
            g.b[c][p] = weighted_target_dot(lights[p].column.data(), sensors, c);
            for (size_t q = 0; q <= p; ++q)
                g.G[c][p * k + q] = g.G[c][q * k + p] = weighted_dot(lights[p].column.data(), lights[q].column.data(), sensors, c);
        }
    }
    return g;
}

// Light l's column replaced by `column` (the others as in `lights`).
void rated_gram_set(RatedGram& g, const std::vector<TypedLight>& lights, size_t l, const std::vector<float>& column,
                    const SensorSet& sensors) {
    const size_t k = g.k;
    for (size_t c = 0; c < 3; ++c) {
        g.b[c][l] = weighted_target_dot(column.data(), sensors, c);
        for (size_t q = 0; q < k; ++q) {
            const double v = weighted_dot(column.data(), q == l ? column.data() : lights[q].column.data(), sensors, c);
            g.G[c][l * k + q] = g.G[c][q * k + l] = v;
        }
    }
}

// Fluxes within 0 <= flux <= upper per channel (bounded least squares on the Gram matrices),
// warm-started from `warm` when given, and the weighted relative error of the result.
RatedFit solve_rated(const RatedGram& g, const std::vector<solver::Rgb3>* warm = nullptr) {
    const size_t k = g.k;
    RatedFit out;
    out.flux.assign(k, solver::Rgb3{0, 0, 0});
    std::vector<double> x(k);
    double yy_total = 0, err_total = 0;
    for (size_t c = 0; c < 3; ++c) {
        const bool same = c > 0 && g.G[c] == g.G[0] && g.b[c] == g.b[0] && g.yy[c] == g.yy[0];
        if (same) {  // a grey problem: the channels' answers are identical
            for (size_t p = 0; p < k; ++p) out.flux[p][c] = out.flux[p][0];
        } else if (g.lower.empty()) {
            for (size_t p = 0; p < k; ++p) x[p] = warm && warm->size() == k ? (*warm)[p][c] : 0.0;
            if (k > 0)
                solver::bounded_nnls_gram(g.G[c].data(), g.b[c].data(), g.upper.data(), k, x.data(), 1e-10,
                                          std::sqrt(g.yy[c]));
            for (size_t p = 0; p < k; ++p) out.flux[p][c] = x[p];
        } else {
            // lower <= x <= upper as x = lower + z, 0 <= z <= upper - lower, b' = b - G lower.
            std::vector<double> bz(k), uz(k);
            for (size_t p = 0; p < k; ++p) {
                double gl = 0;
                for (size_t q = 0; q < k; ++q) gl += g.G[c][q * k + p] * g.lower[q];
                bz[p] = g.b[c][p] - gl;
                uz[p] = std::max(0.0, g.upper[p] - g.lower[p]);
                x[p] = warm && warm->size() == k ? std::max(0.0, (*warm)[p][c] - g.lower[p]) : 0.0;
            }
            if (k > 0) solver::bounded_nnls_gram(g.G[c].data(), bz.data(), uz.data(), k, x.data(), 1e-10, std::sqrt(g.yy[c]));
            for (size_t p = 0; p < k; ++p) out.flux[p][c] = g.lower[p] + x[p];
        }
        double e = g.yy[c];
        for (size_t p = 0; p < k; ++p) {
            const double xp = out.flux[p][c];
            double gx = 0;
            for (size_t q = 0; q < k; ++q) gx += g.G[c][q * k + p] * out.flux[q][c];
            e += xp * (gx - 2 * g.b[c][p]);
        }
        yy_total += g.yy[c];
        err_total += std::max(0.0, e);
    }
    out.error = yy_total > 0 ? 100.0 * std::sqrt(err_total / yy_total) : 0.0;
    return out;
}

// Fluxes of `lights` within 0 <= flux <= flux_max of each one's type, and the error.
RatedFit fit_rated(const std::vector<TypedLight>& lights, const std::vector<Luminaire>& types,
                   const SensorSet& sensors) {
    return solve_rated(rated_gram(lights, types, sensors));
}

double brightest(const solver::Rgb3& f) { return std::max({f[0], f[1], f[2]}); }

// The luminaires' profiles to the estimator (one without profiles refuses here, saying so).
void give_profiles(RadianceEstimator& estimator, const std::vector<Luminaire>& types) {
    estimator.set_profiles(luminaire_profiles(types));
}

}  // namespace

double design_error(const SensorSet& sensors, const std::vector<Light>& lights, const std::vector<Luminaire>& luminaires,
                    RadianceEstimator& estimator) {
    if (!uses_luminaires(lights)) return design_error(sensors, lights, estimator);
    if (sensors.empty()) throw Error("design_error: the sensor set is empty");
    give_profiles(estimator, luminaires);
    const std::vector<LightEmission> emission = design_emission(lights, luminaires);
    estimator.set_sensors(sensor_points(sensors));
    const size_t ns = sensors.size();
    std::vector<double> result(3 * ns, 0.0);
    std::vector<float> e(3 * ns);
    for (size_t l = 0; l < lights.size(); ++l) {
        estimator.estimate_emission(&lights[l].position, &emission[l], 1, 0, ns, e.data(), nullptr);
        for (size_t i = 0; i < ns; ++i)
            for (int c = 0; c < 3; ++c) result[3 * i + c] += double(lights[l].flux[c]) * e[3 * i + c];
    }
    double num = 0, den = 0;
    for (size_t i = 0; i < ns; ++i)
        for (int c = 0; c < 3; ++c) {
            const double w = sensors[i].weight, y = sensors[i].target[c], d = result[3 * i + c] - y;
            num += w * d * d;
            den += w * y * y;
        }
    if (!(den > 0)) throw Error("design_error: every target is zero, so a relative error is undefined");
    return 100.0 * std::sqrt(num / den);
}

LightDesign solve_luminaires(const Scene& scene, const SensorSet& sensors, const std::vector<Luminaire>& types,
                             const CandidateOptions& placement, RadianceEstimator& estimator,
                             const SolveOptions& options, const ContributionOptions& contribution_options,
                             const Progress& progress) {
    using namespace solver;
    using LumClock = std::chrono::steady_clock;
    const auto t0 = LumClock::now();
    if (types.empty()) throw Error("solve: the goal names no luminaires");
    if (options.method != "coverage")
        throw Error("solve: luminaire goals are solved by the coverage method only (got --method " + options.method + ")");
    if (sensors.empty()) throw Error("solve: the goal has no sensors");
    const Vec3 up = scene.up();
    std::vector<Vec3> aims;
    for (const Luminaire& t : types) aims.push_back(luminaire_aim(t, up));  // refuses "free"
    give_profiles(estimator, types);

    // Candidates and columns per type.
    const size_t nt = types.size(), ns = sensors.size(), n3 = 3 * ns;
    std::vector<CandidateSet> sets;
    std::vector<TypeEmissionView> views;
    std::vector<ContributionMatrix> matrices;
    for (size_t t = 0; t < nt; ++t) {
        CandidateOptions o = placement;
        if (types[t].mount) {
            o.mounting = types[t].mount;
            o.mounting_offset = types[t].mount_offset;
            o.near_geometry = 0;
        }
        try {
            sets.push_back(CandidateSet::build(scene, sensors, o));
        } catch (const Error& e) {
            throw Error("luminaire '" + types[t].name + "': " + e.what());
        }
        views.emplace_back(estimator, uint32_t(t), aims[t]);
    }
    for (size_t t = 0; t < nt; ++t)
        matrices.push_back(compute_contributions(views[t], sets[t], sensors, contribution_options, progress));
    const double matrix_s = std::chrono::duration<double>(LumClock::now() - t0).count();
    auto t_discrete = LumClock::now();

    std::vector<SensorPoint> points;
    points.reserve(ns);
    for (const Sensor& s : sensors) points.push_back({s.position, s.normal});

    LightDesign design;
    std::vector<TypedLight> lights;
    size_t limit_all = 0;  // sum of max_count when every type has one
    bool all_limited = true;
    for (const Luminaire& t : types) {
        all_limited = all_limited && t.max_count > 0;
        limit_all += t.max_count;
    }
    SolveOptions so = options;
    if (all_limited && (so.max_lights == 0 || so.max_lights > limit_all)) so.max_lights = limit_all;
    if (so.exact_lights > 0 && so.max_lights > 0 && so.exact_lights > so.max_lights)
        throw Error("solve: exact_lights " + std::to_string(so.exact_lights) + " exceeds the " +
                    std::to_string(so.max_lights) + " lights the luminaires' max_count allow");

    if (nt == 1) {
        // One type: the coverage method as it stands, through the type's view.
        design = solve(sensors, sets[0], matrices[0], views[0], so, progress);
        views[0].set_sensors(points);
        for (const Light& l : design.lights) {
            TypedLight tl;
            tl.position = l.position;
            tl.type = 0;
            tl.candidate = l.candidate;
            tl.column.resize(n3);
            views[0].estimate(&tl.position, 1, 0, ns, tl.column.data(), nullptr);
            lights.push_back(std::move(tl));
        }
    } else {
        // Several types: one pool of candidates (type t's block after type t-1's) for the
        // discrete stages, so the cut search picks the type of each light.
        size_t pool_size = 0;
        std::vector<size_t> first(nt + 1, 0);
        for (size_t t = 0; t < nt; ++t) {
            first[t] = pool_size;
            pool_size += sets[t].size();
        }
        first[nt] = pool_size;
        ContributionMatrix pool(pool_size, ns);
        std::vector<Vec3> positions;
        Bounds domain = sets[0].domain();
        for (size_t t = 0; t < nt; ++t) {
            for (size_t j = 0; j < sets[t].size(); ++j) {
                std::copy(matrices[t].column(j), matrices[t].column(j) + n3, pool.column(first[t] + j));
                positions.push_back(sets[t].positions()[j]);
            }
            domain.lo = min(domain.lo, sets[t].domain().lo);
            domain.hi = max(domain.hi, sets[t].domain().hi);
        }
        const CandidateSet pool_set = CandidateSet::from_positions(positions, domain);
        SolveOptions grid = so;
        grid.refine = false;  // the pool has no mount to move along; refined per type below
        design = solve(sensors, pool_set, pool, estimator, grid, progress);
        t_discrete = LumClock::now();
        auto type_of = [&](int64_t j) {
            return uint32_t(std::upper_bound(first.begin(), first.end(), size_t(j)) - first.begin() - 1);
        };
        PlacedLights placed;
        std::vector<uint32_t> placed_type;
        for (const Light& l : design.lights) {
            const uint32_t t = type_of(l.candidate);
            placed.add(l.position, l.candidate, std::vector<float>(pool.column(size_t(l.candidate)),
                                                                   pool.column(size_t(l.candidate)) + n3));
            placed_type.push_back(t);
        }
        if (options.refine && placed.size() > 0) {
            LeastSquaresSystem system(pool, sensors, options.threads, progress);
            estimator.set_sensors(points);
            std::vector<float> column(n3);
            for (int round = 0; round < 2; ++round) {
                for (uint32_t t = 0; t < nt; ++t) {
                    RefineOptions ro;
                    ro.sweeps = options.refine_sweeps;
                    for (size_t l = 0; l < placed.size(); ++l)
                        if (placed_type[l] == t) ro.movable.push_back(l);
                    if (ro.movable.empty()) continue;
                    std::vector<std::pair<Vec3, uint32_t>> fixed;  // lights of other types keep their positions
                    for (size_t l = 0; l < placed.size(); ++l)
                        if (placed_type[l] != t) fixed.emplace_back(placed.position[l], placed_type[l]);
                    RefineResult r = refine_placed(system, sets[t], views[t], placed, ro, progress);
                    placed = std::move(r.placed);
                    placed_type.assign(placed.size(), t);
                    for (size_t l = 0; l < placed.size(); ++l)
                        for (const auto& f : fixed)
                            if (f.first.x == placed.position[l].x && f.first.y == placed.position[l].y &&
                                f.first.z == placed.position[l].z)
                                placed_type[l] = f.second;
                }
                // A light of one type may do better as another at the same place.
                std::vector<Rgb3> a;
                double current = fit_placed(system, placed, a);
                for (size_t l = 0; l < placed.size(); ++l) {
                    for (uint32_t u = 0; u < nt; ++u) {
                        if (u == placed_type[l] || !sets[u].admissible(placed.position[l])) continue;
                        Vec3 p = placed.position[l];
                        views[u].estimate(&p, 1, 0, ns, column.data(), nullptr);
                        PlacedLights trial = placed;
                        trial.column[l] = column;
                        trial.candidate[l] = -1;
                        const double e = fit_placed(system, trial, a);
                        if (e < current) {
                            current = e;
                            placed = std::move(trial);
                            placed_type[l] = u;
                        }
                    }
                }
            }
        }
        for (size_t l = 0; l < placed.size(); ++l) {
            TypedLight tl;
            tl.position = placed.position[l];
            tl.type = placed_type[l];
            tl.candidate = placed.candidate[l] >= 0 ? placed.candidate[l] - int64_t(first[tl.type]) : -1;
            tl.column = placed.column[l];
            lights.push_back(std::move(tl));
        }
    }
    const auto t_solve = LumClock::now();
    if (nt > 1)  // the pool's refinement ran here, not inside solve()
        for (StageTiming& st : design.timings)
            if (st.stage == "refine") st.seconds = std::chrono::duration<double>(t_solve - t_discrete).count();

    // max_count: an excess light becomes another type with room where it stands, or goes.
    std::vector<size_t> count(nt, 0);
    for (const TypedLight& l : lights) ++count[l.type];
    std::vector<float> column(n3);
    estimator.set_sensors(points);
    for (uint32_t t = 0; t < nt; ++t) {
        while (types[t].max_count > 0 && count[t] > types[t].max_count) {
            RatedFit now = fit_rated(lights, types, sensors);
            size_t weakest = lights.size();
            for (size_t l = 0; l < lights.size(); ++l)
                if (lights[l].type == t && (weakest == lights.size() || brightest(now.flux[l]) < brightest(now.flux[weakest])))
                    weakest = l;
            std::vector<TypedLight> best = lights;
            best.erase(best.begin() + std::ptrdiff_t(weakest));
            double best_error = fit_rated(best, types, sensors).error;
            uint32_t best_type = t;
            for (uint32_t u = 0; u < nt; ++u) {
                if (u == t || (types[u].max_count > 0 && count[u] >= types[u].max_count) ||
                    !sets[u].admissible(lights[weakest].position))
                    continue;
                std::vector<TypedLight> trial = lights;
                trial[weakest].type = u;
                trial[weakest].candidate = -1;
                views[u].estimate(&trial[weakest].position, 1, 0, ns, trial[weakest].column.data(), nullptr);
                const double e = fit_rated(trial, types, sensors).error;
                if (e < best_error) {
                    best_error = e;
                    best = std::move(trial);
                    best_type = u;
                }
            }
            lights = std::move(best);
            --count[t];
            if (best_type != t) ++count[best_type];
        }
    }

    // Off the unbounded fit: judged on the rated fit from here on. Each light's position is
    // polished with its neighbours' fluxes bounded; a light worth less than min_light_gain is
    // pruned; while lights saturate, one more is grown where the residual is largest.
    std::vector<float> cell(nt);
    for (size_t t = 0; t < nt; ++t) {
        cell[t] = sets[t].cell_size();
        if (!(cell[t] > 0)) {
            const Vec3 e = sets[t].domain().extent();
            cell[t] = std::max({e.x, e.y, e.z}) / 50.0f;
        }
    }
    auto polish = [&](std::vector<TypedLight>& ls, size_t sweeps, size_t first_halving = 0) {
        RatedGram gram = rated_gram(ls, types, sensors);
        RatedFit fit_now = solve_rated(gram);
        double current = fit_now.error;
        if (!options.refine) return current;
        std::vector<float> trial_column(n3);
        for (size_t sweep = 0; sweep < sweeps; ++sweep) {
            const double before = current;
            for (size_t l = 0; l < ls.size(); ++l) {
                const uint32_t t = ls[l].type;
                const float step = cell[t] / float(1u << std::min<size_t>(first_halving + sweep, 10));
                RatedGram trial = gram;
                auto objective = [&](Vec3 q) {
                    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !sets[t].admissible(q))
                        return std::numeric_limits<double>::infinity();
                    views[t].estimate(&q, 1, 0, ns, trial_column.data(), nullptr);
                    rated_gram_set(trial, ls, l, trial_column, sensors);
                    return solve_rated(trial, &fit_now.flux).error;
                };
                const size_t budget = ls.size() > 24 ? 20 : 40;
                const solver::LightMove move = solver::simplex_move(sets[t], ls[l].position, current, step, budget, objective);
                if (move.nm.value < current) {
                    ls[l].position = move.best;
                    ls[l].candidate = -1;
                    views[t].estimate(&ls[l].position, 1, 0, ns, ls[l].column.data(), nullptr);
                    rated_gram_set(gram, ls, l, ls[l].column, sensors);
                    fit_now = solve_rated(gram, &fit_now.flux);
                    current = fit_now.error;
                }
            }
            if (before - current <= 1e-3 * before) break;
        }
        return current;
    };
    const double gain = options.min_light_gain;
    double error = polish(lights, 2);
    // Prune: the lights whose removal costs least, re-polished without them.
    for (bool pruned = true; pruned && lights.size() > 1;) {
        pruned = false;
        std::vector<std::pair<double, size_t>> cost;
        RatedGram gram = rated_gram(lights, types, sensors);
        const RatedFit all = solve_rated(gram);
        for (size_t l = 0; l < lights.size(); ++l) {
            RatedGram off = gram;
            off.upper[l] = 0;  // switched off
            cost.emplace_back(solve_rated(off, &all.flux).error, l);
        }
        std::sort(cost.begin(), cost.end());
        for (size_t c = 0; c < std::min<size_t>(3, cost.size()) && !pruned; ++c) {
            if (options.exact_lights > 0 && lights.size() <= options.exact_lights) break;
            std::vector<TypedLight> without = lights;
            without.erase(without.begin() + std::ptrdiff_t(cost[c].second));
            const double e = polish(without, 3);
            if (e <= error + gain) {
                lights = std::move(without);
                error = e;
                pruned = true;
            }
        }
    }
    // Grow while a light is held at its rating and one more helps.
    for (size_t round = 0; round < 32; ++round) {
        RatedFit now = fit_rated(lights, types, sensors);
        bool saturated = false;
        for (size_t l = 0; l < lights.size(); ++l)
            saturated = saturated || brightest(now.flux[l]) >= types[lights[l].type].flux_max * (1 - 1e-6);
        if (!saturated) break;
        if (so.max_lights > 0 && lights.size() >= so.max_lights) break;
        if (options.exact_lights > 0 && lights.size() >= options.exact_lights) break;
        std::vector<double> residual(n3);
        for (size_t i = 0; i < ns; ++i)
            for (size_t c = 0; c < 3; ++c) {
                double v = sensors[i].target[int(c)];
                for (size_t l = 0; l < lights.size(); ++l) v -= now.flux[l][c] * lights[l].column[3 * i + c];
                residual[3 * i + c] = v * sensors[i].weight;
            }
        double best_score = 0;
        uint32_t best_type = 0;
        size_t best_j = 0;
        std::vector<size_t> used(nt, 0);
        for (const TypedLight& l : lights) ++used[l.type];
        for (uint32_t t = 0; t < nt; ++t) {
            if (types[t].max_count > 0 && used[t] >= types[t].max_count) continue;
            for (size_t j = 0; j < sets[t].size(); ++j) {
                const float* col = matrices[t].column(j);
                double num = 0, norm = 0;
                for (size_t i = 0; i < ns; ++i)
                    for (size_t c = 0; c < 3; ++c) {
                        num += residual[3 * i + c] * col[3 * i + c];
                        norm += double(sensors[i].weight) * col[3 * i + c] * col[3 * i + c];
                    }
                const double score = norm > 0 ? num / std::sqrt(norm) : 0.0;
                if (score > best_score) {
                    best_score = score;
                    best_type = t;
                    best_j = j;
                }
            }
        }
        if (!(best_score > 0)) break;
        std::vector<TypedLight> grown = lights;
        TypedLight add;
        add.position = sets[best_type].positions()[best_j];
        add.type = best_type;
        add.candidate = int64_t(best_j);
        add.column.assign(matrices[best_type].column(best_j), matrices[best_type].column(best_j) + n3);
        grown.push_back(std::move(add));
        const double e = polish(grown, 2);
        if (!(e < error - gain)) break;
        lights = std::move(grown);
        error = e;
    }

    // A last polish with ever finer simplices (each sweep halves the step): positions to a
    // fraction of a millimetre where the goal allows it.
    error = polish(lights, 6, 2);

    // Rated fluxes. A light the fit leaves below its flux_min is either held on at flux_min or
    // switched off, whichever leaves the smaller error (the rest re-fitted each time); a light
    // left dark goes.
    RatedGram gram = rated_gram(lights, types, sensors);
    gram.lower.assign(lights.size(), 0.0);
    RatedFit fit = solve_rated(gram);
    std::vector<char> off(lights.size(), 0), held(lights.size(), 0);
    for (;;) {
        size_t worst = lights.size();
        double worst_flux = std::numeric_limits<double>::infinity();
        for (size_t l = 0; l < lights.size(); ++l) {
            if (off[l] || held[l]) continue;
            const double f = brightest(fit.flux[l]), fmin = types[lights[l].type].flux_min;
            if (fmin > 0 && f < fmin * (1 - 1e-9) && f < worst_flux) {
                worst = l;
                worst_flux = f;
            }
        }
        if (worst == lights.size()) break;
        RatedGram on = gram, gone = gram;
        on.lower[worst] = types[lights[worst].type].flux_min;
        gone.upper[worst] = 0;
        gone.lower[worst] = 0;
        const RatedFit fit_on = solve_rated(on, &fit.flux), fit_off = solve_rated(gone, &fit.flux);
        if (fit_on.error < fit_off.error) {
            gram = std::move(on);
            fit = fit_on;
            held[worst] = 1;
        } else {
            gram = std::move(gone);
            fit = fit_off;
            off[worst] = 1;
        }
    }
    {
        double fmax = 0;
        for (const auto& f : fit.flux) fmax = std::max(fmax, brightest(f));
        std::vector<TypedLight> kept;
        for (size_t l = 0; l < lights.size(); ++l) {
            if (!(brightest(fit.flux[l]) > 1e-9 * fmax)) off[l] = 1;  // left dark
            if (!off[l]) kept.push_back(std::move(lights[l]));
        }
        lights = std::move(kept);
    }
    // The fluxes of the lights kept, with the held ones' lower bounds (an off light's column no
    // longer counts, so this is the same fit without it).
    {
        RatedGram final_gram = rated_gram(lights, types, sensors);
        final_gram.lower.assign(lights.size(), 0.0);
        size_t j = 0;
        for (size_t l = 0; l < held.size(); ++l) {
            if (off[l]) continue;
            if (j < lights.size() && held[l]) final_gram.lower[j] = types[lights[j].type].flux_min;
            ++j;
        }
        fit = solve_rated(final_gram);
    }
    if (lights.empty())
        throw Error("solve: no luminaire within its rated flux brings the result closer to the goal");

    // The design.
    design.lights.clear();
    design.schedule.clear();
    for (size_t t = 0; t < nt; ++t) {
        ScheduleRow row;
        row.luminaire = types[t].name;
        row.photometry = types[t].photometry_path;
        row.flux_max = types[t].flux_max;
        design.schedule.push_back(row);
    }
    design.installed_watts = 0;
    for (size_t l = 0; l < lights.size(); ++l) {
        const TypedLight& tl = lights[l];
        const Luminaire& lu = types[tl.type];
        if (!sets[tl.type].admissible(tl.position))
            throw Error("solve: internal error: a '" + lu.name + "' ends off its admissible positions; please report this");
        Light out;
        out.position = tl.position;
        out.flux = Rgb(float(fit.flux[l][0]), float(fit.flux[l][1]), float(fit.flux[l][2]));
        out.candidate = tl.candidate;
        out.luminaire = lu.name;
        out.aim = aims[tl.type];
        out.dimming = std::clamp(brightest(fit.flux[l]) / lu.flux_max, 0.0, 1.0);
        out.watts = lu.watts * out.dimming;
        design.installed_watts += out.watts;
        design.schedule[tl.type].count += 1;
        design.schedule[tl.type].watts += out.watts;
        design.lights.push_back(std::move(out));
    }
    design.error = fit.error;
    design.estimator = estimator.info().name;
    design.sensor_count = ns;
    design.candidate_count = 0;
    for (const CandidateSet& s : sets) design.candidate_count += s.size();
    design.options.emplace_back("luminaire_types", std::to_string(nt));
    const auto t_end = LumClock::now();
    design.timings.erase(std::remove_if(design.timings.begin(), design.timings.end(),
                                        [](const StageTiming& st) { return st.stage == "total"; }),
                         design.timings.end());
    design.timings.insert(design.timings.begin(), {"luminaire columns", matrix_s});
    design.timings.push_back({"rated fit", std::chrono::duration<double>(t_end - t_solve).count()});
    design.timings.push_back({"total", std::chrono::duration<double>(t_end - t0).count()});
    return design;
}

}  // namespace ilp
