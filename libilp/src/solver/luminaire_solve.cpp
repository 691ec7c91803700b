// solve_luminaires(): the coverage method with luminaires as candidates. Every luminaire type
// gets its own candidate set (on its mount) and contribution columns through its profile and
// aim; one type runs the whole coverage pipeline (solve()) through a view of the estimator that
// emits as that type; several types share one pool of candidates for the discrete stages, so
// the cut search chooses each light's type, and are then refined type by type along their
// mounts, with a type swap per light judged on the error. Last, the fluxes are fitted within
// the rated bounds (0 <= flux <= flux_max; a light below flux_min is held at it or switched off,
// whichever leaves the smaller error, and the rest re-fitted) and max_count is enforced.
// A type aimed "free" enters the discrete stages as 13 aim variants (down and two tilted rings),
// each with its own columns; in the rated stage its lights move position and aim in one simplex
// within the max_tilt cone, and neighbouring free lights are tried merged. No two lights end
// closer than kMinLuminaireSpacing (luminaire.hpp). docs/luminaires.md has the numbers.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "solver/bounded_nnls.hpp"
#include "solver/kernels.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/nelder_mead.hpp"
#include "solver/refine.hpp"

namespace ilp {

namespace {


// A light of a luminaire design while it is being solved.
struct TypedLight {
    Vec3 position;
    uint32_t type = 0;     // the luminaire (index into the goal's types)
    uint32_t variant = 0;  // its aim variant (one per type, several for an aim "free" type)
    Vec3 aim{0, -1, 0};    // unit
    int64_t candidate = -1;  // index into the variant's candidates, or -1 once moved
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

// The source with the luminaires' profiles (an estimator without profiles refuses on its first
// call, saying so).
ColumnSource profiled(const ColumnSource& source, const std::vector<Luminaire>& types) {
    return source.with_profiles(luminaire_profiles(types));
}

// Two unit vectors orthogonal to `up` and to each other: the tilt plane's axes.
void lum_tilt_basis(Vec3 up, Vec3& e1, Vec3& e2) {
    const Vec3 ref = std::fabs(up.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 0, 1};
    e1 = normalize(ref - up * dot(ref, up));
    e2 = normalize(cross(up, e1));
}

// An aim "free" light's aim from its tilt coordinates t = (a, b) (radians): tilted by
// min(|t|, max_tilt) from -up towards a e1 + b e2.
Vec3 lum_tilted_aim(float a, float b, Vec3 up, Vec3 e1, Vec3 e2, double max_tilt_rad) {
    const double r = std::sqrt(double(a) * a + double(b) * b);
    if (!(r > 0)) return up * -1.0f;
    const double theta = std::min(r, max_tilt_rad);
    const Vec3 side = (e1 * float(a / r) + e2 * float(b / r));
    return normalize(up * float(-std::cos(theta)) + side * float(std::sin(theta)));
}

// The tilt coordinates of a unit aim (the inverse of lum_tilted_aim inside the cone).
void lum_tilt_of(Vec3 aim, Vec3 up, Vec3 e1, Vec3 e2, float& a, float& b) {
    const double theta = std::acos(std::clamp(double(-dot(aim, up)), -1.0, 1.0));
    const double x = dot(aim, e1), y = dot(aim, e2), r = std::sqrt(x * x + y * y);
    a = r > 0 ? float(theta * x / r) : 0.0f;
    b = r > 0 ? float(theta * y / r) : 0.0f;
}

// A Nelder-Mead simplex in any dimension (standard coefficients: reflect 1, expand 2, contract
// 1/2, shrink 1/2) from x0 (objective f0, known) with an axis step per coordinate (mirrored
// when the first is refused: objective infinite). Stops after `budget` calls, when the values
// agree to a relative 1e-7, or when the simplex has shrunk below 1 % of its steps.
struct LumSimplex {
    std::vector<double> x;
    double value;
};
LumSimplex lum_simplex(const std::vector<double>& x0, double f0, const std::vector<double>& step, size_t budget,
                       const std::function<double(const std::vector<double>&)>& f) {
    const size_t n = x0.size();
    std::vector<std::vector<double>> v(n + 1, x0);
    std::vector<double> fv(n + 1, f0);
    size_t calls = 0;
    for (size_t i = 0; i < n; ++i) {
        v[i + 1][i] += step[i];
        fv[i + 1] = f(v[i + 1]);
        ++calls;
        if (!std::isfinite(fv[i + 1])) {
            v[i + 1][i] = x0[i] - step[i];
            fv[i + 1] = f(v[i + 1]);
            ++calls;
        }
    }
    std::vector<size_t> order(n + 1);
    std::vector<double> c(n), xr(n), xe(n), xc(n);
    auto along = [&](std::vector<double>& out, double t) {  // c + t (c - worst)
        for (size_t k = 0; k < n; ++k) out[k] = c[k] + t * (c[k] - v[order[n]][k]);
    };
    while (calls < budget) {
        for (size_t i = 0; i <= n; ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return fv[a] < fv[b]; });
        const double lo = fv[order[0]], hi = fv[order[n]];
        if (std::isfinite(hi) && hi - lo <= 1e-7 * std::fabs(lo)) break;
        double size = 0;
        for (size_t i = 1; i <= n; ++i)
            for (size_t k = 0; k < n; ++k)
                size = std::max(size, std::fabs(v[order[i]][k] - v[order[0]][k]) / step[k]);
        if (size < 0.01) break;
        std::fill(c.begin(), c.end(), 0.0);
        for (size_t i = 0; i < n; ++i)
            for (size_t k = 0; k < n; ++k) c[k] += v[order[i]][k] / double(n);
        along(xr, 1.0);
        const double fr = f(xr);
        ++calls;
        const size_t w = order[n];
        if (fr < lo) {
            along(xe, 2.0);
            const double fe = f(xe);
            ++calls;
            if (fe < fr) { v[w] = xe; fv[w] = fe; } else { v[w] = xr; fv[w] = fr; }
        } else if (fr < fv[order[n - 1]]) {
            v[w] = xr;
            fv[w] = fr;
        } else {
            along(xc, fr < hi ? 0.5 : -0.5);
            const double fc = f(xc);
            ++calls;
            if (fc < std::min(fr, hi)) {
                v[w] = xc;
                fv[w] = fc;
            } else {
                for (size_t i = 1; i <= n && calls < budget; ++i) {
                    std::vector<double>& p = v[order[i]];
                    for (size_t k = 0; k < n; ++k) p[k] = v[order[0]][k] + 0.5 * (p[k] - v[order[0]][k]);
                    fv[order[i]] = f(p);
                    ++calls;
                }
            }
        }
    }
    size_t best = 0;
    for (size_t i = 1; i <= n; ++i)
        if (fv[i] < fv[best]) best = i;
    return {v[best], fv[best]};
}

// The discrete aims a type's candidates are tried with: its one aim, or, for aim "free", down
// and two rings of kFreeAzimuths azimuths at max_tilt / 2 and max_tilt (the second ring turned
// by half a step), so the cut search picks each light's aim to within max_tilt / 4 and the
// polish refines it continuously.
constexpr int kFreeAzimuths = 6;
constexpr double kLumRadPerDeg = 3.14159265358979323846 / 180.0;
std::vector<Vec3> lum_variant_aims(const Luminaire& t, Vec3 up) {
    if (t.aim != AimRule::Free) return {luminaire_aim(t, up)};
    std::vector<Vec3> out = {up * -1.0f};
    const double tilt = t.max_tilt_deg * kLumRadPerDeg;
    if (!(tilt > 0)) return out;
    Vec3 e1, e2;
    lum_tilt_basis(up, e1, e2);
    for (int ring = 1; ring <= 2; ++ring)
        for (int k = 0; k < kFreeAzimuths; ++k) {
            const double phi = 2 * 180 * kLumRadPerDeg * (k + 0.5 * (ring - 1)) / kFreeAzimuths, r = tilt * ring / 2;
            out.push_back(lum_tilted_aim(float(r * std::cos(phi)), float(r * std::sin(phi)), up, e1, e2, tilt));
        }
    return out;
}

}  // namespace

double design_error(const SensorSet& sensors, const std::vector<Light>& lights, const std::vector<Luminaire>& luminaires,
                    const ColumnSource& source) {
    if (!uses_luminaires(lights)) return design_error(sensors, lights, source);
    if (sensors.empty()) throw Error("design_error: the sensor set is empty");
    source.require_sensors(sensors, "design_error");
    const ColumnSource lum = profiled(source, luminaires);
    const std::vector<LightEmission> emission = design_emission(lights, luminaires);
    const size_t ns = sensors.size();
    std::vector<double> result(3 * ns, 0.0);
    std::vector<float> e(3 * ns);
    for (size_t l = 0; l < lights.size(); ++l) {
        lum.emission_columns(&lights[l].position, &emission[l], 1, 0, ns, e.data());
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
                             const CandidateOptions& placement, const ColumnSource& source,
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
    // Aim variants: one per type, or down and two tilted rings for an aim "free" type; each
    // variant has its own contribution columns over its type's candidates.
    std::vector<Vec3> aims;          // per variant
    std::vector<uint32_t> base_of;   // per variant: its type
    std::vector<uint32_t> first_variant;  // per type
    for (uint32_t t = 0; t < types.size(); ++t) {
        first_variant.push_back(uint32_t(aims.size()));
        for (const Vec3& a : lum_variant_aims(types[t], up)) {
            aims.push_back(a);
            base_of.push_back(t);
        }
    }
    Vec3 tilt_e1, tilt_e2;
    lum_tilt_basis(up, tilt_e1, tilt_e2);
    source.require_sensors(sensors, "solve");
    const ColumnSource lum = profiled(source, types);

    // Candidates per type, columns per variant.
    const size_t nt = types.size(), nv = aims.size(), ns = sensors.size(), n3 = 3 * ns;
    std::vector<CandidateSet> sets;
    std::vector<ColumnSource> views;  // per variant: its type's profile at its aim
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
    }
    for (size_t v = 0; v < nv; ++v) views.push_back(lum.with_emission(aimed_emission(base_of[v], aims[v])));
    for (size_t v = 0; v < nv; ++v)
        matrices.push_back(compute_contributions(views[v], sets[base_of[v]], contribution_options, progress));
    // A light's unit-flux column at `position`, through its type's profile and its own aim.
    auto light_column = [&](const TypedLight& l, Vec3 position, float* out) {
        const LightEmission em = aimed_emission(l.type, l.aim);
        lum.emission_columns(&position, &em, 1, 0, ns, out);
    };
    auto set_variant = [&](TypedLight& l, uint32_t v) {
        l.variant = v;
        l.type = base_of[v];
        l.aim = aims[v];
    };
    const double matrix_s = std::chrono::duration<double>(LumClock::now() - t0).count();
    auto t_discrete = LumClock::now();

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

    if (nv == 1) {
        // One type with one aim: the coverage method as it stands, through the type's view.
        design = solve(sensors, sets[0], matrices[0], views[0], so, progress);
        for (const Light& l : design.lights) {
            TypedLight tl;
            tl.position = l.position;
            set_variant(tl, 0);
            tl.candidate = l.candidate;
            tl.column.resize(n3);
            views[0].columns(&tl.position, 1, tl.column.data());
            lights.push_back(std::move(tl));
        }
    } else {
        // Several types or aims: one pool of candidates (variant v's block after variant
        // v-1's) for the discrete stages, so the cut search picks the type and aim of each light.
        size_t pool_size = 0;
        std::vector<size_t> first(nv + 1, 0);
        for (size_t v = 0; v < nv; ++v) {
            first[v] = pool_size;
            pool_size += sets[base_of[v]].size();
        }
        first[nv] = pool_size;
        ContributionMatrix pool(pool_size, ns);
        std::vector<Vec3> positions;
        Bounds domain = sets[0].domain();
        for (size_t v = 0; v < nv; ++v) {
            const CandidateSet& set = sets[base_of[v]];
            for (size_t j = 0; j < set.size(); ++j) {
                std::copy(matrices[v].column(j), matrices[v].column(j) + n3, pool.column(first[v] + j));
                positions.push_back(set.positions()[j]);
            }
            domain.lo = min(domain.lo, set.domain().lo);
            domain.hi = max(domain.hi, set.domain().hi);
        }
        const CandidateSet pool_set = CandidateSet::from_positions(positions, domain);
        SolveOptions grid = so;
        grid.refine = false;  // the pool has no mount to move along; refined per type below
        design = solve(sensors, pool_set, pool, source, grid, progress);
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
            std::vector<float> column(n3);
            for (int round = 0; round < 2; ++round) {
                for (uint32_t t = 0; t < nv; ++t) {
                    RefineOptions ro;
                    ro.sweeps = options.refine_sweeps;
                    for (size_t l = 0; l < placed.size(); ++l)
                        if (placed_type[l] == t) ro.movable.push_back(l);
                    if (ro.movable.empty()) continue;
                    // Lights of other variants keep their positions and columns, so each light
                    // out that matches one of them in both (each matched at most once) is that
                    // light; the rest are this variant's. Variants of one free type share
                    // positions: a position alone would not tell them apart.
                    const PlacedLights before = placed;
                    const std::vector<uint32_t> before_type = placed_type;
                    RefineResult r = refine_placed(system, sets[base_of[t]], views[t], placed, ro, progress);
                    placed = std::move(r.placed);
                    placed_type.assign(placed.size(), t);
                    std::vector<char> matched(before.size(), 0);
                    for (size_t l = 0; l < placed.size(); ++l) {
                        const Vec3 p = placed.position[l];
                        for (size_t m = 0; m < before.size(); ++m) {
                            const Vec3 q = before.position[m];
                            if (matched[m] || before_type[m] == t || q.x != p.x || q.y != p.y || q.z != p.z ||
                                before.column[m] != placed.column[l])
                                continue;
                            matched[m] = 1;
                            placed_type[l] = before_type[m];
                            break;
                        }
                    }
                }
                // A light of one type may do better as another at the same place.
                std::vector<Rgb3> a;
                double current = fit_placed(system, placed, a);
                for (size_t l = 0; l < placed.size(); ++l) {
                    for (uint32_t u = 0; u < nv; ++u) {
                        if (u == placed_type[l] || !sets[base_of[u]].admissible(placed.position[l])) continue;
                        Vec3 p = placed.position[l];
                        views[u].columns(&p, 1, column.data());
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
            set_variant(tl, placed_type[l]);
            tl.candidate = placed.candidate[l] >= 0 ? placed.candidate[l] - int64_t(first[tl.variant]) : -1;
            tl.column = placed.column[l];
            lights.push_back(std::move(tl));
        }
    }
    const auto t_solve = LumClock::now();
    if (nv > 1)  // the pool's refinement ran here, not inside solve()
        for (StageTiming& st : design.timings)
            if (st.stage == "refine") st.seconds = std::chrono::duration<double>(t_solve - t_discrete).count();

    // max_count: an excess light becomes another type with room where it stands, or goes.
    std::vector<size_t> count(nt, 0);
    for (const TypedLight& l : lights) ++count[l.type];
    std::vector<float> column(n3);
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
            for (uint32_t v = 0; v < nv; ++v) {  // each aim of each other type
                const uint32_t u = base_of[v];
                if (u == t || (types[u].max_count > 0 && count[u] >= types[u].max_count) ||
                    !sets[u].admissible(lights[weakest].position))
                    continue;
                std::vector<TypedLight> trial = lights;
                set_variant(trial[weakest], v);
                trial[weakest].candidate = -1;
                views[v].columns(&trial[weakest].position, 1, trial[weakest].column.data());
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
    // Whether q is closer than kMinLuminaireSpacing to a light of ls other than `self`.
    auto crowded = [&](const std::vector<TypedLight>& ls, size_t self, Vec3 q) {
        for (size_t m = 0; m < ls.size(); ++m)
            if (m != self && length(ls[m].position - q) < kMinLuminaireSpacing) return true;
        return false;
    };
    // Of two lights closer than kMinLuminaireSpacing the dimmer goes (the rest re-fitted), until
    // no such pair is left.
    auto space_out = [&](std::vector<TypedLight>& ls) {
        for (bool removed = true; removed && ls.size() > 1;) {
            removed = false;
            for (size_t a = 0; a < ls.size() && !removed; ++a)
                for (size_t b = a + 1; b < ls.size() && !removed; ++b) {
                    if (!(length(ls[a].position - ls[b].position) < kMinLuminaireSpacing)) continue;
                    const RatedFit now = fit_rated(ls, types, sensors);
                    const size_t dimmer = brightest(now.flux[b]) <= brightest(now.flux[a]) ? b : a;
                    ls.erase(ls.begin() + std::ptrdiff_t(dimmer));
                    removed = true;
                }
        }
    };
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
                const size_t budget = ls.size() > 24 ? 20 : 40;
                const double tilt_max = types[t].max_tilt_deg * kLumRadPerDeg;
                if (types[t].aim == AimRule::Free && tilt_max > 0) {
                    // An aim "free" light: its position and aim in one simplex (the two are
                    // nearly interchangeable for where a spot's beam lands, so moving them in
                    // turn crawls along that valley). Coordinates: the mount's tangent axes (or
                    // x, y, z off the mount) and the tilt coordinates (radians), the aim kept
                    // inside the max_tilt cone.
                    const bool mounted = sets[t].mounted();
                    const CandidateSet::MoveFrame frame = sets[t].move_frame(ls[l].position);
                    const size_t dims = mounted ? size_t(frame.dims) : 3;
                    const Vec3 origin = ls[l].position;
                    auto position_at = [&](const std::vector<double>& x) {
                        if (!mounted) return origin + Vec3{float(x[0]), float(x[1]), float(x[2])};
                        float u[3] = {0, 0, 0};
                        for (size_t k = 0; k < dims; ++k) u[k] = float(x[k]);
                        return sets[t].place(frame, u);
                    };
                    Vec3 tilt0{0, 0, 0};
                    lum_tilt_of(ls[l].aim, up, tilt_e1, tilt_e2, tilt0.x, tilt0.y);
                    std::vector<double> x0(dims + 2, 0.0), steps(dims + 2, double(step));
                    x0[dims] = tilt0.x;
                    x0[dims + 1] = tilt0.y;
                    // An aim on the cone's edge reads back a hair outside it (float rounding):
                    // the start is scaled back onto the edge, so the simplex starts inside.
                    const double r0 = std::sqrt(x0[dims] * x0[dims] + x0[dims + 1] * x0[dims + 1]);
                    if (r0 > tilt_max) {
                        x0[dims] *= tilt_max / r0;
                        x0[dims + 1] *= tilt_max / r0;
                    }
                    steps[dims] = steps[dims + 1] = tilt_max / 4 / double(1u << std::min<size_t>(first_halving + sweep, 10));
                    auto joint = [&](const std::vector<double>& x) {
                        const double a = x[dims], b = x[dims + 1];
                        if (!(a * a + b * b <= tilt_max * tilt_max * (1 + 1e-9))) return std::numeric_limits<double>::infinity();
                        const Vec3 q = position_at(x);
                        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !sets[t].admissible(q) ||
                            crowded(ls, l, q))
                            return std::numeric_limits<double>::infinity();
                        TypedLight probe;
                        probe.type = t;
                        probe.aim = lum_tilted_aim(float(a), float(b), up, tilt_e1, tilt_e2, tilt_max);
                        light_column(probe, q, trial_column.data());
                        rated_gram_set(trial, ls, l, trial_column, sensors);
                        return solve_rated(trial, &fit_now.flux).error;
                    };
                    const LumSimplex best = lum_simplex(x0, current, steps, 2 * budget, joint);
                    if (best.value < current) {
                        ls[l].position = position_at(best.x);
                        ls[l].aim = lum_tilted_aim(float(best.x[dims]), float(best.x[dims + 1]), up, tilt_e1, tilt_e2, tilt_max);
                        ls[l].candidate = -1;
                        light_column(ls[l], ls[l].position, ls[l].column.data());
                        rated_gram_set(gram, ls, l, ls[l].column, sensors);
                        fit_now = solve_rated(gram, &fit_now.flux);
                        current = fit_now.error;
                    }
                    continue;
                }
                auto objective = [&](Vec3 q) {
                    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !sets[t].admissible(q) ||
                        crowded(ls, l, q))
                        return std::numeric_limits<double>::infinity();
                    light_column(ls[l], q, trial_column.data());
                    rated_gram_set(trial, ls, l, trial_column, sensors);
                    return solve_rated(trial, &fit_now.flux).error;
                };
                const solver::LightMove move = solver::simplex_move(sets[t], ls[l].position, current, step, budget, objective);
                if (move.nm.value < current) {
                    ls[l].position = move.best;
                    ls[l].candidate = -1;
                    light_column(ls[l], ls[l].position, ls[l].column.data());
                    rated_gram_set(gram, ls, l, ls[l].column, sensors);
                    fit_now = solve_rated(gram, &fit_now.flux);
                    current = fit_now.error;
                }
            }
            if (before - current <= 1e-3 * before) break;
        }
        return current;
    };
    // One more light where the rated fit's residual is largest: the candidate (of any variant
    // with room under its type's max_count, not crowded by `ls`) whose column correlates best
    // with it. `any` takes the best even when none correlates positively (to meet exact_lights).
    // False when there is no such candidate.
    auto add_light = [&](std::vector<TypedLight>& ls, const RatedFit& now, bool any) {
        std::vector<double> residual(n3);
        for (size_t i = 0; i < ns; ++i)
            for (size_t c = 0; c < 3; ++c) {
                double v = sensors[i].target[int(c)];
                for (size_t l = 0; l < ls.size(); ++l) v -= now.flux[l][c] * ls[l].column[3 * i + c];
                residual[3 * i + c] = v * sensors[i].weight;
            }
        double best_score = -std::numeric_limits<double>::infinity();
        bool found = false;
        uint32_t best_type = 0;
        size_t best_j = 0;
        std::vector<size_t> used(nt, 0);
        for (const TypedLight& l : ls) ++used[l.type];
        for (uint32_t v = 0; v < nv; ++v) {
            const uint32_t t = base_of[v];
            if (types[t].max_count > 0 && used[t] >= types[t].max_count) continue;
            for (size_t j = 0; j < sets[t].size(); ++j) {
                if (crowded(ls, ls.size(), sets[t].positions()[j])) continue;
                const float* col = matrices[v].column(j);
                double num = 0, norm = 0;
                for (size_t i = 0; i < ns; ++i)
                    for (size_t c = 0; c < 3; ++c) {
                        num += residual[3 * i + c] * col[3 * i + c];
                        norm += double(sensors[i].weight) * col[3 * i + c] * col[3 * i + c];
                    }
                const double score = norm > 0 ? num / std::sqrt(norm) : 0.0;
                if (score > best_score) {
                    best_score = score;
                    best_type = v;
                    best_j = j;
                    found = true;
                }
            }
        }
        if (!found || !(any || best_score > 0)) return false;
        TypedLight add;
        add.position = sets[base_of[best_type]].positions()[best_j];
        set_variant(add, best_type);
        add.candidate = int64_t(best_j);
        add.column.assign(matrices[best_type].column(best_j), matrices[best_type].column(best_j) + n3);
        ls.push_back(std::move(add));
        return true;
    };
    const double gain = options.min_light_gain;
    space_out(lights);
    // Spacing out may take a design below exact_lights: it is grown back, each light where the
    // residual is largest and no closer than kMinLuminaireSpacing to the others.
    while (options.exact_lights > 0 && lights.size() < options.exact_lights) {
        const size_t before = lights.size();
        if (!add_light(lights, fit_rated(lights, types, sensors), true))
            throw Error("solve: exact_lights " + std::to_string(options.exact_lights) + " cannot be met: only " +
                        std::to_string(before) + " luminaires fit at least " + std::to_string(int(std::lround(kMinLuminaireSpacing * 1000))) +
                        " mm apart on the candidates (and within max_count)");
    }
    double error = polish(lights, 2);
    // Merge (aim "free" types only): the discrete aims are max_tilt / 2 apart, so the grid may
    // light one spot's patch with two neighbouring lights of two aims. Each free light and its
    // nearest neighbour of the same type are tried as one light at their flux-weighted position
    // and aim (re-polished); the closest pairs first, kept when the error rises by less than
    // min_light_gain.
    auto tilt_coords = [&](Vec3 aim) {
        Vec3 q{0, 0, 0};
        lum_tilt_of(aim, up, tilt_e1, tilt_e2, q.x, q.y);
        return q;
    };
    for (bool merged = true; merged && lights.size() > 1;) {
        merged = false;
        if (options.exact_lights > 0 && lights.size() <= options.exact_lights) break;
        std::vector<std::pair<float, std::pair<size_t, size_t>>> pairs;
        for (size_t l = 0; l < lights.size(); ++l) {
            if (types[lights[l].type].aim != AimRule::Free) continue;
            size_t nearest = lights.size();
            for (size_t m = 0; m < lights.size(); ++m)
                if (m != l && lights[m].type == lights[l].type &&
                    (nearest == lights.size() ||
                     length(lights[m].position - lights[l].position) < length(lights[nearest].position - lights[l].position)))
                    nearest = m;
            if (nearest < lights.size() && nearest > l)
                pairs.push_back({length(lights[nearest].position - lights[l].position), {l, nearest}});
            else if (nearest < l) {
                bool seen = false;  // the pair (nearest, l) is listed once
                for (const auto& p : pairs) seen = seen || (p.second.first == nearest && p.second.second == l);
                if (!seen) pairs.push_back({length(lights[nearest].position - lights[l].position), {nearest, l}});
            }
        }
        std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        const RatedFit now = fit_rated(lights, types, sensors);
        for (size_t c = 0; c < std::min<size_t>(pairs.size(), 6) && !merged; ++c) {
            const size_t a = pairs[c].second.first, b = pairs[c].second.second;
            const uint32_t t = lights[a].type;
            const double fa = brightest(now.flux[a]), fb = brightest(now.flux[b]);
            if (!(fa + fb > 0)) continue;
            const float wa = float(fa / (fa + fb)), wb = 1.0f - wa;
            std::vector<TypedLight> one = lights;
            TypedLight& m = one[a];
            const Vec3 mid = lights[a].position * wa + lights[b].position * wb;
            m.position = sets[t].admissible(mid) ? mid : (fa >= fb ? lights[a].position : lights[b].position);
            const Vec3 q = tilt_coords(lights[a].aim) * wa + tilt_coords(lights[b].aim) * wb;
            m.aim = lum_tilted_aim(q.x, q.y, up, tilt_e1, tilt_e2, types[t].max_tilt_deg * kLumRadPerDeg);
            m.candidate = -1;
            light_column(m, m.position, m.column.data());
            one.erase(one.begin() + std::ptrdiff_t(b));
            if (crowded(one, a, one[a].position)) continue;
            const double e = polish(one, 4);
            if (e <= error + gain) {
                lights = std::move(one);
                error = e;
                merged = true;
            }
        }
    }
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
        std::vector<TypedLight> grown = lights;
        if (!add_light(grown, now, false)) break;
        const double e = polish(grown, 2);
        if (!(e < error - gain)) break;
        lights = std::move(grown);
        error = e;
    }

    // A last polish with ever finer simplices (each sweep halves the step): positions to a
    // fraction of a millimetre where the goal allows it.
    error = polish(lights, 6, 2);
    space_out(lights);  // no move or light added above comes closer; this is the guarantee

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
    if (options.exact_lights > 0 && lights.size() != options.exact_lights)
        throw Error("solve: exact_lights " + std::to_string(options.exact_lights) + " cannot be met: " +
                    std::to_string(lights.size()) +
                    " luminaires are left once those below their flux_min or left dark by the rated fit are off");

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
        out.aim = lu.aim == AimRule::Free ? normalize(tl.aim) : tl.aim;
        if (lu.aim == AimRule::Free) {
            // The tilt as atan2(sine, cosine) in double: acos of a float cosine near 1 resolves
            // it to ~0.02 degrees only, the sine keeps float's relative precision at any tilt.
            const double ax = out.aim.x, ay = out.aim.y, az = out.aim.z, ux = up.x, uy = up.y, uz = up.z;
            const double down = -(ax * ux + ay * uy + az * uz);
            const double cx = ay * uz - az * uy, cy = az * ux - ax * uz, cz = ax * uy - ay * ux;
            const double tilt = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), down);
            if (!(tilt <= lu.max_tilt_deg * kLumRadPerDeg * (1 + 1e-5)))
                throw Error("solve: internal error: a '" + lu.name + "' ends tilted beyond its max_tilt; please report this");
        }
        out.dimming = std::clamp(brightest(fit.flux[l]) / lu.flux_max, 0.0, 1.0);
        out.watts = lu.watts * out.dimming;
        design.installed_watts += out.watts;
        design.schedule[tl.type].count += 1;
        design.schedule[tl.type].watts += out.watts;
        design.lights.push_back(std::move(out));
    }
    design.error = fit.error;
    design.estimator = source.estimator_info().name;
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
