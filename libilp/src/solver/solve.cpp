// solve(): the four stages of the coverage method wired together, with the input checks that
// turn a bad problem into an ilp::Error instead of a meaningless design.
#include "ilp/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "solver/baselines/method_dispatch.hpp"
#include "solver/complement_search.hpp"
#include "solver/cut_search.hpp"
#include "solver/design_refinement.hpp"
#include "solver/initial_configuration.hpp"
#include "solver/light_tree.hpp"
#include "parallel/parallel_for.hpp"
#include "solver/refine.hpp"
#include "solver/warm_start.hpp"
#include "solver/nnls.hpp"

namespace ilp {

namespace {

using Clock = std::chrono::steady_clock;

std::string num(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

void check_options(const SolveOptions& o) {
    if (!(o.eps_opt > 0 && o.eps_opt <= 1))
        throw Error("solve: eps_opt must be in (0, 1] (a fraction, 0.25 = 25 %), got " + num(o.eps_opt));
    if (!(o.eps_improv >= 0 && o.eps_improv < 1))
        throw Error("solve: eps_improv must be in [0, 1), got " + num(o.eps_improv));
    if (o.exact_lights > 0 && o.max_lights > 0 && o.exact_lights > o.max_lights)
        throw Error("solve: exact_lights (" + std::to_string(o.exact_lights) + ") exceeds max_lights (" +
                    std::to_string(o.max_lights) + ")");
    if (!(o.presence_threshold >= 0 && o.presence_threshold < 1))
        throw Error("solve: presence_threshold must be in [0, 1), got " + num(o.presence_threshold));
    if (o.mutation_candidates == 0) throw Error("solve: mutation_candidates must be at least 1");
    if (o.refine && o.refine_sweeps == 0) throw Error("solve: refine_sweeps must be at least 1 when refining");
    if (!(o.bound_ratio == 0 || (o.bound_ratio >= 1 && std::isfinite(o.bound_ratio))))
        throw Error("solve: bound_ratio must be 0 (off) or >= 1, got " + num(o.bound_ratio));
    if (!(o.bound_eps_improv > 0 && o.bound_eps_improv < 1))
        throw Error("solve: bound_eps_improv must be in (0, 1), got " + num(o.bound_eps_improv));
    if (!(o.min_light_gain >= 0 && o.min_light_gain < 100))
        throw Error("solve: min_light_gain must be in [0, 100) percentage points, got " + num(o.min_light_gain));
}

void check_inputs(const SensorSet& sensors, const CandidateSet& candidates, const ContributionMatrix& m,
                  unsigned threads) {
    if (sensors.empty()) throw Error("solve: the goal has no sensors");
    if (candidates.size() == 0) throw Error("solve: there are no candidate lights");
    if (m.sensors() != sensors.size() || m.candidates() != candidates.size())
        throw Error("solve: the contribution matrix is " + std::to_string(m.candidates()) + " candidates x " +
                    std::to_string(m.sensors()) + " sensors, but there are " + std::to_string(candidates.size()) +
                    " candidates and " + std::to_string(sensors.size()) + " sensors");
    bool any = false;
    for (size_t i = 0; i < sensors.size(); ++i) {
        const Sensor& s = sensors[i];
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(s.target[c]) || s.target[c] < 0)
                throw Error("solve: sensor " + std::to_string(i) + " (region " + std::to_string(s.region) +
                            ") has an invalid target " + num(s.target[c]));
            any |= s.target[c] > 0 && s.weight > 0;
        }
        if (!std::isfinite(s.weight) || s.weight < 0)
            throw Error("solve: sensor " + std::to_string(i) + " has an invalid weight " + num(s.weight));
    }
    if (!any) throw Error("solve: every target is zero (or has zero weight): there is nothing to light");

    // A region asking for light that no candidate reaches can never be satisfied: say which.
    const size_t ns = sensors.size(), n3 = 3 * ns;
    std::vector<std::vector<char>> reached(parallel::resolve_threads(threads), std::vector<char>(ns, 0));
    parallel::parallel_partition(m.candidates(), threads, [&](size_t b, size_t e, unsigned w) {
        std::vector<char>& r = reached[w];
        for (size_t j = b; j < e; ++j) {
            const float* col = m.column(j);
            for (size_t k = 0; k < n3; ++k)
                if (col[k] > 0) r[k / 3] = 1;
        }
    });
    uint32_t max_region = 0;
    for (const Sensor& s : sensors) max_region = std::max(max_region, s.region);
    std::vector<char> wants(max_region + 1, 0), gets(max_region + 1, 0);
    for (size_t i = 0; i < ns; ++i) {
        const Sensor& s = sensors[i];
        if (!(s.weight > 0) || !(s.target.r > 0 || s.target.g > 0 || s.target.b > 0)) continue;
        wants[s.region] = 1;
        for (auto& r : reached)
            if (r[i]) gets[s.region] = 1;
    }
    std::string dark;
    for (uint32_t r = 0; r <= max_region; ++r)
        if (wants[r] && !gets[r]) dark += (dark.empty() ? "" : ", ") + std::to_string(r);
    if (!dark.empty())
        throw Error("solve: no candidate light reaches goal region(s) " + dark +
                    " (indices into the goal's regions); widen the candidate box or relax the candidate filters");
}

Light light_of(const CandidateSet& candidates, uint32_t j, const solver::Rgb3& a) {
    Light l;
    l.position = candidates.positions()[j];
    l.flux = Rgb(float(a[0]), float(a[1]), float(a[2]));
    l.candidate = j;
    return l;
}

// The invariant every method keeps: each light of a design is admissible. Every stage only ever
// proposes admissible positions, so a failure here is a bug, reported as one rather than written.
void check_admissible(const CandidateSet& candidates, const LightDesign& design) {
    for (size_t k = 0; k < design.lights.size(); ++k) {
        const Vec3 p = design.lights[k].position;
        if (candidates.admissible(p)) continue;
        throw Error("solve: internal error: light " + std::to_string(k + 1) + " of the " + design.method +
                    " design at (" + num(p.x) + ", " + num(p.y) + ", " + num(p.z) +
                    ") is not admissible (outside the admissible space, too near a surface or the goal, or off "
                    "its mount); please report this");
    }
}

// The bound (LightDesign::bound_error): the error of the NNLS optimum over every candidate,
// overall (weighted, as the design's error) and per region.
void record_bound(const solver::LeastSquaresSystem& system, const SensorSet& sensors, const solver::SparseSolution& full,
                  LightDesign& design) {
    const std::vector<float> r = system.residual(full.index, full.a);
    const std::vector<float>& y = system.target();
    const std::vector<float>& w3 = system.weights3();
    uint32_t regions = 0;
    for (const Sensor& s : sensors) regions = std::max(regions, s.region + 1);
    std::vector<double> diff2(regions, 0), goal2(regions, 0);
    double wd = 0, wy = 0;
    for (size_t i = 0; i < sensors.size(); ++i)
        for (size_t c = 0; c < 3; ++c) {
            const double d = r[3 * i + c], t = y[3 * i + c], w = w3[3 * i + c];
            diff2[sensors[i].region] += d * d;
            goal2[sensors[i].region] += t * t;
            wd += w * d * d;
            wy += w * t * t;
        }
    design.bound_error = wy > 0 ? 100.0 * std::sqrt(wd / wy) : 0.0;
    design.regions.resize(std::max<size_t>(design.regions.size(), regions));
    for (uint32_t g = 0; g < regions; ++g) {
        design.regions[g].region = g;
        // A dark region has no relative error (as in the report): -1.
        design.regions[g].bound_error = goal2[g] > 0 ? 100.0 * std::sqrt(diff2[g] / goal2[g]) : -1.0;
    }
}

std::vector<Light> lights_of(const CandidateSet& candidates, const solver::LightConfiguration& c) {
    std::vector<Light> out;
    for (size_t p = 0; p < c.lights.size(); ++p) out.push_back(light_of(candidates, c.lights[p], c.a[p]));
    return out;
}

// The design's header: method, estimator, sizes, seed and the options that produced it.
LightDesign coverage_design(const SensorSet& sensors, const CandidateSet& candidates, const ColumnSource& source,
                            const SolveOptions& options) {
    LightDesign design;
    design.method = "coverage";
    design.estimator = source.estimator_info().name;
    design.sensor_count = sensors.size();
    design.candidate_count = candidates.size();
    design.seed = options.seed;
    design.options = {{"eps_opt", num(options.eps_opt)},
                      {"eps_improv", num(options.eps_improv)},
                      {"improv_patience", std::to_string(options.improv_patience)},
                      {"max_lights", std::to_string(options.max_lights)},
                      {"exact_lights", std::to_string(options.exact_lights)},
                      {"presence_threshold", num(options.presence_threshold)},
                      {"annealing_iterations", std::to_string(options.annealing_iterations)},
                      {"annealing_patience", std::to_string(options.annealing_patience)},
                      {"mutation_candidates", std::to_string(options.mutation_candidates)},
                      {"refine", options.refine ? "true" : "false"},
                      {"refine_sweeps", std::to_string(options.refine_sweeps)},
                      {"refine_search", options.refine_search ? "true" : "false"},
                      {"min_light_gain", num(options.min_light_gain)},
                      {"bound_ratio", num(options.bound_ratio)},
                      {"bound_eps_improv", num(options.bound_eps_improv)},
                      {"seed", std::to_string(options.seed)}};
    return design;
}

using solver::ComplementSearch;
using solver::CutOutcome;
using solver::CutSearchResult;
using solver::LeastSquaresSystem;
using solver::LightConfiguration;

// With a prescribed count above the tree's depth, the deepest level grown by complements.
void grow_levels_to(LeastSquaresSystem& system, const ComplementSearch& search, const CandidateSet& candidates,
                    size_t exact_lights, std::vector<LightConfiguration>& levels) {
    if (exact_lights <= levels.size()) return;
    LightConfiguration c = levels.back();
    while (levels.size() < exact_lights) {
        LightConfiguration g = solver::grow_configuration(system, search, c, c.lights.size() + 1);
        if (g.lights.size() == c.lights.size())
            throw Error("solve: exact_lights " + std::to_string(exact_lights) + " exceeds the " +
                        std::to_string(candidates.size()) + " candidates");
        levels.push_back(g);
        c = g;
    }
}

// Every cut the search judged, with its tree and annealed lights (LightDesign::cuts).
void record_cuts(const CandidateSet& candidates, const std::vector<LightConfiguration>& levels,
                 const CutSearchResult& cuts, LightDesign& design) {
    for (const CutOutcome& c : cuts.cuts) {
        CutRecord r;
        r.light_count = c.light_count;
        r.tree_error = c.tree_error;
        r.lights = lights_of(candidates, levels[c.light_count - 1]);
        if (c.annealed) {
            r.annealed_error = c.annealing.best.error;
            r.convergence = c.annealing.convergence;
            r.annealed_lights = lights_of(candidates, c.annealing.best);
        }
        design.cuts.push_back(std::move(r));
    }
}

}  // namespace

LightDesign solve(const SensorSet& sensors, const CandidateSet& candidates,
                  const ContributionMatrix& contributions, const ColumnSource& source,
                  const SolveOptions& options, const Progress& progress) {
    return solver::solve_coverage(sensors, candidates, contributions, source, options, progress, nullptr);
}

namespace solver {

LightDesign solve_coverage(const SensorSet& sensors, const CandidateSet& candidates,
                           const ContributionMatrix& contributions, const ColumnSource& source,
                           const SolveOptions& options, const Progress& progress,
                           std::vector<uint32_t>* bound_set) {
    source.require_sensors(sensors, "solve");
    // The comparison methods share every input with the coverage method (same sensors,
    // candidates, matrix and estimator), so a table compares methods and nothing else.
    if (options.method != "coverage") {
        LightDesign d = solve_baseline(sensors, candidates, contributions, source, options, progress);
        check_admissible(candidates, d);
        // The same bound as the coverage method's, so every method's report can be judged by it.
        LeastSquaresSystem system(contributions, sensors, options.threads, progress);
        record_bound(system, sensors, nnls_all(system, {}, nullptr, progress), d);
        return d;
    }
    const auto t_start = Clock::now();
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    check_options(options);
    check_inputs(sensors, candidates, contributions, options.threads);

    LightDesign design = coverage_design(sensors, candidates, source, options);

    // 1. P_initial.
    LeastSquaresSystem system(contributions, sensors, options.threads, progress);
    NnlsReport nnls_report;
    SparseSolution full;
    LightConfiguration initial =
        initial_configuration(system, options.presence_threshold, &nnls_report, progress, &full);
    record_bound(system, sensors, full, design);
    if (bound_set) *bound_set = full.index;
    if (initial.lights.empty())
        throw Error("solve: NNLS over all candidates found no light that brings the result closer to the goal");
    design.initial_light_count = initial.lights.size();
    progress.report("nnls", 1.0);
    const auto t_nnls = Clock::now();

    // 2. The light tree.
    // Large problems get the reduced-dimension prefilter (bench_solver measures its recall and
    // speed); small ones the exact scan, which is then cheaper than building the basis.
    ComplementSearchOptions so;
    so.threads = options.threads;
    if (candidates.size() >= 3000 && 3 * sensors.size() >= 512) so.prefilter_dims = 128;
    ComplementSearch search(system, so, progress);
    std::vector<LightConfiguration> levels = build_light_tree(system, search, initial, progress);
    grow_levels_to(system, search, candidates, options.exact_lights, levels);
    progress.report("tree", 1.0);
    const auto t_tree = Clock::now();

    // 3. The optimal cut.
    AnnealingOptions ao;
    ao.iterations = options.annealing_iterations;
    ao.mutation_candidates = options.mutation_candidates;
    ao.patience = options.annealing_patience;
    ao.seed = options.seed;
    CutSearchResult cuts = search_cuts(system, search, levels, options, ao, progress);
    record_cuts(candidates, levels, cuts, design);
    progress.report("cut search", 1.0);
    const auto t_cut = Clock::now();

    // 4. Continuous refinement.
    design.error_before_refine = cuts.best.error;
    if (options.refine) {
        RefineResult refined = refine_design(system, search, candidates, sensors, source, cuts.best, options,
                                             design.bound_error, progress);
        design.lights = refined.lights;
        design.error = refined.error;
    } else {
        for (size_t p = 0; p < cuts.best.lights.size(); ++p)
            if (cuts.best.a[p][0] > 0 || cuts.best.a[p][1] > 0 || cuts.best.a[p][2] > 0)
                design.lights.push_back(light_of(candidates, cuts.best.lights[p], cuts.best.a[p]));
        design.error = cuts.best.error;
    }
    check_admissible(candidates, design);
    check_exact_count(design, options);
    const auto t_end = Clock::now();
    design.timings = {{"nnls", seconds(t_start, t_nnls)},
                      {"tree", seconds(t_nnls, t_tree)},
                      {"cut search", seconds(t_tree, t_cut)},
                      {"refine", seconds(t_cut, t_end)},
                      {"total", seconds(t_start, t_end)}};
    return design;
}

LightDesign solve_warm(const SensorSet& sensors, const CandidateSet& candidates,
                       const ContributionMatrix& contributions, const ColumnSource& source,
                       const std::vector<Light>& previous, const std::vector<char>& changed,
                       const SolveOptions& options, const Progress& progress, std::vector<uint32_t>& bound_set) {
    source.require_sensors(sensors, "solve");
    if (options.method != "coverage")
        throw Error("solve: a warm start needs the coverage method (got " + options.method + ")");
    const auto t_start = Clock::now();
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    check_options(options);
    check_inputs(sensors, candidates, contributions, options.threads);
    LightDesign design = coverage_design(sensors, candidates, source, options);
    design.options.emplace_back("warm_start", "true");

    // The bound, as a cold solve computes it, from the previous optimum's working set.
    LeastSquaresSystem system(contributions, sensors, options.threads, progress);
    const auto t_system = Clock::now();
    NnlsAllOptions no;
    for (uint32_t j : bound_set)
        if (j < candidates.size()) no.warm.push_back(j);
    const SparseSolution full = nnls_all(system, no, nullptr, progress);
    record_bound(system, sensors, full, design);
    bound_set = full.index;
    if (full.index.empty())
        throw Error("solve: NNLS over all candidates found no light that brings the result closer to the goal");
    // |P_initial| as the cold solve counts it (the presence threshold on the optimum).
    double amax = 0;
    for (const Rgb3& a : full.a) amax = std::max({amax, a[0], a[1], a[2]});
    for (const Rgb3& a : full.a)
        if (std::max({a[0], a[1], a[2]}) > options.presence_threshold * amax) ++design.initial_light_count;
    progress.report("nnls", 1.0);
    const auto t_nnls = Clock::now();

    // The previous lights with their columns at these sensors: a grid light's from the matrix,
    // the others' through the source (one call for all).
    const size_t n3 = system.n3();
    PlacedLights start;
    std::vector<Vec3> off_grid;
    std::vector<size_t> off_slot;
    for (const Light& l : previous) {
        if (!candidates.admissible(l.position)) continue;
        const bool on_grid = l.candidate >= 0 && size_t(l.candidate) < candidates.size() &&
                             candidates.positions()[size_t(l.candidate)] == l.position;
        if (on_grid) {
            const float* c = system.column(size_t(l.candidate));
            start.add(l.position, l.candidate, std::vector<float>(c, c + n3));
        } else {
            off_slot.push_back(start.size());
            off_grid.push_back(l.position);
            start.add(l.position, -1, {});
        }
    }
    if (start.size() == 0) throw Error("solve: no light of the previous design is admissible here to start from");
    if (!off_grid.empty()) {
        const std::vector<float> cols = source.columns(off_grid);
        for (size_t k = 0; k < off_grid.size(); ++k)
            start.column[off_slot[k]].assign(cols.begin() + std::ptrdiff_t(k * n3), cols.begin() + std::ptrdiff_t((k + 1) * n3));
    }
    std::vector<Rgb3> a;
    design.error_before_refine = fit_placed(system, start, a);

    // The few queries of a shortened search: the exact scan (the prefilter's basis costs more).
    ComplementSearchOptions so;
    so.threads = options.threads;
    const ComplementSearch search(system, so, progress);
    if (options.refine) {
        // Move the lights that light the edit: those putting at least 5 % of their light on a
        // sensor whose target or weight changed (all of them where that is unknown).
        LocalRefinement local;
        if (changed.size() == sensors.size()) {
            for (size_t l = 0; l < start.size(); ++l) {
                double on = 0, all = 0;
                for (size_t k = 0; k < n3; ++k) {
                    const double v = start.column[l][k];
                    all += v;
                    if (changed[k / 3]) on += v;
                }
                if (all > 0 && on >= 0.05 * all) local.movable.push_back(l);
            }
            if (local.movable.empty()) local.movable.push_back(0);  // nothing near the edit: a token sweep
        }
        RefineResult refined = refine_design_local(system, search, candidates, sensors, source, std::move(start),
                                                   options, design.bound_error, local, progress);
        design.lights = refined.lights;
        design.error = refined.error;
    } else {
        for (size_t l = 0; l < start.size(); ++l)
            if (a[l][0] > 0 || a[l][1] > 0 || a[l][2] > 0)
                design.lights.emplace_back(start.position[l],
                                           Rgb(float(a[l][0]), float(a[l][1]), float(a[l][2])), start.candidate[l]);
        design.error = design.error_before_refine;
    }
    check_admissible(candidates, design);
    check_exact_count(design, options);
    const auto t_end = Clock::now();
    design.timings = {{"system", seconds(t_start, t_system)},
                      {"nnls", seconds(t_system, t_nnls)},
                      {"refine", seconds(t_nnls, t_end)},
                      {"total", seconds(t_start, t_end)}};
    return design;
}

}  // namespace solver

}  // namespace ilp
