// solve_requirements(): the least-power design that meets a requirements goal.
//
//  1. Candidates: per luminaire type its admissible positions (on its mount), or, without
//     luminaires, the admissible grid of isotropic lights; their columns at the search sensors
//     through the estimator, reduced to scalar lux (the mean of the three channels).
//  2. The relaxation: the flux LP (flux_lp.hpp) over every candidate at once. It is feasible
//     iff any design on these candidates is, and its power is a lower bound on theirs; when it
//     is infeasible, each region is tried alone to say which requirement fails and by how much.
//  3. The count: the LP's basic solution already lights few candidates; from those, the light
//     with the least power is dropped and the LP re-solved while the power stays within
//     count_tolerance of the relaxation's (and while max_count demands it). A light left below
//     its type's flux_min is switched off when the rest can still meet the goal, else held at
//     flux_min (both re-solved).
//  4. Compliance at independent check sensors (a fresh set each round). Where a region fails,
//     its mean requirement is raised by the shortfall (plus a margin), and the check sensors
//     that broke its U0 or max join the search sensors as bound rows (not as samples of its
//     mean); steps 1-3 run again, a bounded number of rounds.
//  5. With a GI estimator (RequirementOptions::gi_estimator): the lights of that direct-light
//     design traced with it, their fluxes re-solved (and lights dropped) on the interreflected
//     columns, candidates added where that LP cannot meet the requirements, and compliance
//     judged with it at fresh check sensors (gi_requirements.cpp).
// Steps 2-4 are one route (the LP elimination). The other (RequirementOptions::positions,
// coverage_route.cpp) takes positions and count from the coverage method's light tree and a cut
// search judged by the LP's power, closed by the same LP and count reduction; by default both run,
// each with its own compliance rounds, and the compliant design with the least power is kept.
// The LP over every candidate is refused above RequirementOptions::max_lp_entries (candidates x
// sensors).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <numeric>

#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/requirements.hpp"
#include "ilp/scene.hpp"
#include "requirements/flux_lp.hpp"
#include "requirements/requirement_search.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace requirements {

std::vector<RegionLimits> region_limits(const Goal& goal, const SensorSet& sensors, const std::vector<Tightening>& tight) {
    std::vector<RegionLimits> out(goal.regions.size());
    // A sensor of weight 0 was added from a failed check: it bounds (U0, max) but is no sample of
    // the region's mean, which stays the uniform sampling's.
    for (size_t i = 0; i < sensors.size(); ++i)
        if (sensors[i].region < out.size()) {
            out[sensors[i].region].sensors.push_back(uint32_t(i));
            if (sensors[i].weight > 0) out[sensors[i].region].mean_sensors.push_back(uint32_t(i));
        }
    for (size_t r = 0; r < out.size(); ++r) {
        if (!goal.regions[r].requirement) continue;
        const Requirement& q = *goal.regions[r].requirement;
        const Tightening t = r < tight.size() ? tight[r] : Tightening{};
        if (q.dark) {
            out[r].max = goal.dark_level * t.max;
        } else {
            // 1e-6 above the bound: the check's slack then never fails a binding LP row.
            out[r].mean_min = q.maintained / goal.maintenance_factor * t.mean * (1 + 1e-6);
            if (q.uniformity > 0) out[r].uniformity = std::min(1.0, q.uniformity + t.uniformity + 1e-6);
            if (q.max) out[r].max = *q.max * t.max;
        }
    }
    return out;
}

FluxProblem subproblem(const CandidatePool& pool, const std::vector<size_t>& lights, const std::vector<RegionLimits>& limits) {
    FluxProblem p;
    p.sensors = pool.sensors;
    p.regions = limits;
    for (size_t j : lights) {
        const LightKind& k = pool.kinds[pool.kind[j]];
        p.columns.push_back(pool.column(j));
        p.cost.push_back(k.cost_per_flux);
        p.lower.push_back(0.0);
        p.upper.push_back(k.flux_max);
    }
    return p;
}

std::string percent_text(double v) {
    return ::ilp::core::printf_number("%.1f %%", v);
}

std::string lux(double v) {
    return ::ilp::core::printf_number("%.4g lx", v);
}

std::string why_infeasible(const Goal& goal, const CandidatePool& pool, const std::vector<RegionLimits>& limits) {
    std::vector<size_t> all(pool.size());
    std::iota(all.begin(), all.end(), size_t(0));
    const FluxProblem whole = subproblem(pool, all, limits);
    const double mf = goal.maintenance_factor;
    std::string out;
    auto add = [&](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
    for (size_t r = 0; r < limits.size(); ++r) {
        if (!goal.regions[r].requirement) continue;
        const std::string name = "region '" + goal.regions[r].name + "'";
        if (limits[r].sensors.empty()) {
            add(name + " has no sensors");
            continue;
        }
        FluxProblem alone = whole;
        for (size_t s = 0; s < alone.regions.size(); ++s)
            if (s != r) alone.regions[s] = RegionLimits{};
        if (solve_flux_lp(alone).feasible) continue;
        // The mean first (within the region's own max), then the uniformity with the mean met.
        FluxProblem mean_only = alone;
        mean_only.regions[r].uniformity = 0;
        const double best = max_region_mean(mean_only, r);
        if (best < limits[r].mean_min * (1 - 1e-9)) {
            add(name + ": the maintained illuminance reaches at most " + lux(mf * best) + " (Em asks " +
                lux(mf * limits[r].mean_min) + ", " + percent_text(100.0 * (1 - best / limits[r].mean_min)) +
                " short) with every admissible light at full output" +
                (std::isfinite(limits[r].max) ? " and within its max" : ""));
            continue;
        }
        double lo = 0, hi = limits[r].uniformity;
        for (int it = 0; it < 20; ++it) {
            const double mid = 0.5 * (lo + hi);
            FluxProblem u = alone;
            u.regions[r].uniformity = mid;
            (solve_flux_lp(u).feasible ? lo : hi) = mid;
        }
        char buf[160];
        std::snprintf(buf, sizeof buf, ": uniformity U0 reaches at most %.3f with Em met (asked %.3f)", lo,
                      limits[r].uniformity);
        add(name + buf);
    }
    if (!out.empty()) return out;
    // Each region can be met alone: a bound of one conflicts with another's light.
    for (size_t r = 0; r < limits.size(); ++r) {
        if (!std::isfinite(limits[r].max)) continue;
        FluxProblem relaxed = whole;
        relaxed.regions[r].max = std::numeric_limits<double>::infinity();
        if (solve_flux_lp(relaxed).feasible)
            add("region '" + goal.regions[r].name + "' cannot stay at or below " + lux(limits[r].max) +
                " while the other regions get their light");
    }
    if (out.empty()) out = "the regions' requirements cannot be met together by the admissible lights";
    return out;
}

SearchResult search(const CandidatePool& pool, const std::vector<RegionLimits>& limits, const RequirementOptions& options,
                    const std::vector<size_t>& max_count) {
    SearchResult out;
    std::vector<size_t> all(pool.size());
    std::iota(all.begin(), all.end(), size_t(0));
    const FluxSolution relax = solve_flux_lp(subproblem(pool, all, limits));
    if (!relax.feasible) return out;
    out.relaxation_feasible = true;
    out.relaxation = relax.objective;
    double peak = 0;
    for (double f : relax.flux) peak = std::max(peak, f);
    std::vector<size_t> lights;
    std::vector<double> flux;
    for (size_t j = 0; j < all.size(); ++j)
        if (relax.flux[j] > 1e-9 * peak) {
            lights.push_back(j);
            flux.push_back(relax.flux[j]);
        }
    out.notes.push_back("relaxation: " + std::to_string(lights.size()) + " of " + std::to_string(pool.size()) +
                        " candidates lit");
    out.support = lights;
    std::vector<double> lower(lights.size(), 0.0);
    // Solve over `ls` with lower bounds `lo`; lights left dark are dropped.
    auto resolve = [&](std::vector<size_t>& ls, std::vector<double>& lo, std::vector<double>& fx, double& power) {
        FluxProblem p = subproblem(pool, ls, limits);
        p.lower = lo;
        const FluxSolution s = solve_flux_lp(p);
        if (!s.feasible) return false;
        double top = 0;
        for (double f : s.flux) top = std::max(top, f);
        std::vector<size_t> keep;
        std::vector<double> keep_lo, keep_fx;
        for (size_t k = 0; k < ls.size(); ++k)
            if (s.flux[k] > 1e-9 * top || lo[k] > 0) {
                keep.push_back(ls[k]);
                keep_lo.push_back(lo[k]);
                keep_fx.push_back(s.flux[k]);
            }
        ls = std::move(keep);
        lo = std::move(keep_lo);
        fx = std::move(keep_fx);
        power = s.objective;
        return true;
    };
    double power = relax.objective;
    if (!resolve(lights, lower, flux, power)) return out;
    const double allowed = relax.objective * (1 + options.count_tolerance);
    auto light_power = [&](size_t k) { return pool.kinds[pool.kind[lights[k]]].cost_per_flux * flux[k]; };
    // Lights switched off for max_count or flux_min stay off; lights held at flux_min stay on.
    // Where the working set alone cannot close the gap a removal leaves, the LP runs again over
    // every candidate not switched off (it may light new ones).
    std::vector<char> banned(pool.size(), 0);
    std::vector<double> held(pool.size(), 0.0);
    auto attempt = [&](std::vector<size_t>& ls, std::vector<double>& lo, std::vector<double>& fx, double& pw) {
        if (resolve(ls, lo, fx, pw)) return true;
        std::vector<size_t> all_ls;
        std::vector<double> all_lo;
        for (size_t j = 0; j < pool.size(); ++j)
            if (!banned[j]) {
                all_ls.push_back(j);
                all_lo.push_back(held[j]);
            }
        if (!resolve(all_ls, all_lo, fx, pw)) return false;
        ls = std::move(all_ls);
        lo = std::move(all_lo);
        return true;
    };
    // max_count: the weakest light of an over-full kind goes, whatever it costs.
    for (size_t t = 0; t < max_count.size(); ++t) {
        while (max_count[t] > 0) {
            size_t n = 0, weakest = lights.size();
            for (size_t k = 0; k < lights.size(); ++k)
                if (pool.kind[lights[k]] == t) {
                    ++n;
                    if (weakest == lights.size() || flux[k] < flux[weakest]) weakest = k;
                }
            if (n <= max_count[t]) break;
            std::vector<size_t> ls = lights;
            std::vector<double> lo = lower, fx;
            banned[lights[weakest]] = 1;
            ls.erase(ls.begin() + std::ptrdiff_t(weakest));
            lo.erase(lo.begin() + std::ptrdiff_t(weakest));
            double pw = 0;
            if (!attempt(ls, lo, fx, pw)) {
                out.notes.push_back("max_count of '" + pool.kinds[t].name + "' (" + std::to_string(max_count[t]) +
                                    ") leaves the requirements unmet on these candidates");
                return out;
            }
            lights = std::move(ls);
            lower = std::move(lo);
            flux = std::move(fx);
            power = pw;
        }
    }
    // Fewer lights while the power allows: the cheapest light first, a few tries per round.
    for (bool dropped = true; dropped && lights.size() > 1;) {
        dropped = false;
        std::vector<size_t> order(lights.size());
        std::iota(order.begin(), order.end(), size_t(0));
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
            return light_power(a) < light_power(b) || (light_power(a) == light_power(b) && lights[a] < lights[b]);
        });
        for (size_t t = 0; t < std::min<size_t>(64, order.size()) && !dropped; ++t) {
            std::vector<size_t> ls = lights;
            std::vector<double> lo = lower, fx;
            ls.erase(ls.begin() + std::ptrdiff_t(order[t]));
            lo.erase(lo.begin() + std::ptrdiff_t(order[t]));
            double pw = 0;
            if (resolve(ls, lo, fx, pw) && pw <= allowed) {
                lights = std::move(ls);
                lower = std::move(lo);
                flux = std::move(fx);
                power = pw;
                dropped = true;
            }
        }
    }
    // flux_min: a light below it goes off when the rest can do without it, else is held at it.
    for (;;) {
        size_t low = lights.size();
        for (size_t k = 0; k < lights.size(); ++k) {
            const double fmin = pool.kinds[pool.kind[lights[k]]].flux_min;
            if (fmin > 0 && lower[k] == 0 && flux[k] < fmin * (1 - 1e-9) && (low == lights.size() || flux[k] < flux[low]))
                low = k;
        }
        if (low == lights.size()) break;
        std::vector<size_t> ls = lights;
        std::vector<double> lo = lower, fx;
        ls.erase(ls.begin() + std::ptrdiff_t(low));
        lo.erase(lo.begin() + std::ptrdiff_t(low));
        double pw = 0;
        banned[lights[low]] = 1;
        if (attempt(ls, lo, fx, pw)) {
            lights = std::move(ls);
            lower = std::move(lo);
            flux = std::move(fx);
            power = pw;
            continue;
        }
        banned[lights[low]] = 0;
        ls = lights;
        lo = lower;
        lo[low] = held[lights[low]] = pool.kinds[pool.kind[lights[low]]].flux_min;
        if (!attempt(ls, lo, fx, pw)) {
            out.notes.push_back("flux_min: a light can be neither switched off nor held at its flux_min");
            return out;
        }
        lights = std::move(ls);
        lower = std::move(lo);
        flux = std::move(fx);
        power = pw;
    }
    for (size_t t = 0; t < max_count.size(); ++t) {
        size_t n = 0;
        for (size_t j : lights) n += pool.kind[j] == t;
        if (max_count[t] > 0 && n > max_count[t]) {
            out.notes.push_back("flux_min and max_count of '" + pool.kinds[t].name +
                                "' together leave the requirements unmet (the greedy search found no design)");
            return out;
        }
    }
    out.feasible = true;
    out.power = power;
    out.lights = std::move(lights);
    out.flux = std::move(flux);
    return out;
}

size_t tighten_after_check(const Goal& goal, const SensorSet& check, const std::vector<Rgb>& at_check,
                           const ComplianceReport& report, double m, std::vector<Tightening>& tight,
                           SensorSet& search_sensors) {
    // Tighten: a short mean by its shortfall (plus the margin); U0 by its shortfall (at most
    // 0.1) plus the margin, and max by the margin; and the check sensors that broke U0 or max
    // (the worst 32 per region) join the search as bound rows only.
    size_t added = 0;
    for (size_t r = 0; r < report.regions.size(); ++r) {
        const RegionCompliance& c = report.regions[r];
        if (c.compliant || !goal.regions[r].requirement || c.sensors == 0) continue;
        const Requirement& q = c.required;
        if (!q.dark && c.maintained > 0 && c.maintained < q.maintained) tight[r].mean *= q.maintained / c.maintained * (1 + m);
        const double hi = q.dark ? goal.dark_level : (q.max ? *q.max : std::numeric_limits<double>::infinity());
        const double lo = q.dark ? 0.0 : q.uniformity * c.mean;
        std::vector<std::pair<double, size_t>> bad;  // (how far out, sensor)
        for (size_t i = 0; i < check.size(); ++i) {
            if (check[i].region != r) continue;
            const double e = (double(at_check[i].r) + at_check[i].g + at_check[i].b) / 3.0;
            if (e < lo) bad.emplace_back((lo - e) / std::max(lo, 1e-12), i);
            else if (e > hi) bad.emplace_back((e - hi) / hi, i);
        }
        std::sort(bad.begin(), bad.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
        for (size_t k = 0; k < std::min<size_t>(32, bad.size()); ++k) {
            Sensor extra = check[bad[k].second];
            extra.weight = 0;  // a bound row, not a sample of the mean
            search_sensors.push_back(extra);
            ++added;
        }
        if (q.uniformity > 0 && c.uniformity < q.uniformity)
            tight[r].uniformity += std::min(q.uniformity - c.uniformity, 0.1) + m * q.uniformity;
        if (!q.dark && q.max && c.max > *q.max) tight[r].max *= 1 - m;
        if (q.dark && c.max > goal.dark_level) tight[r].max *= 1 - m;
    }
    return added;
}

}  // namespace requirements

RequirementDesign solve_requirements(const Scene& scene, const Goal& goal, const SensorSet& sensors,
                                     const CheckSampler& check_sampler, const CandidateOptions& placement,
                                     RadianceEstimator& estimator, const RequirementOptions& options,
                                     const ContributionOptions& contribution, const Progress& progress) {
    using namespace requirements;
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    if (goal.kind != GoalKind::Requirements) throw Error("solve_requirements: the goal is not a requirements goal");
    if (sensors.empty()) throw Error("solve_requirements: the goal has no sensors");
    if (!check_sampler) throw Error("solve_requirements: no check sensor sampler");
    if (!(options.count_tolerance >= 0)) throw Error("solve_requirements: count_tolerance must be >= 0");
    CandidatePool pool = build_pool(scene, goal, sensors, placement, estimator, contribution, progress);
    double pool_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<size_t> max_count;
    for (const LightKind& k : pool.kinds) max_count.push_back(k.max_count);
    // The LP's matrix is dense (every candidate lights most sensors): past this many entries CLP
    // takes minutes and gigabytes (measured: 20,000 candidates x 600 sensors ran 6 CPU minutes
    // without an answer), so the solve is refused with the numbers instead.
    const double entries = double(pool.size()) * double(sensors.size());
    if (options.method == "lp" && entries > options.max_lp_entries)
        throw Error(goal.source, 0,
                    "requirements: the LP over " + std::to_string(pool.size()) + " candidates x " +
                        std::to_string(sensors.size()) + " sensors (" + ::ilp::core::printf_number("%.3g", entries) +
                        " matrix entries) is too large to solve in reasonable time (limit " +
                        ::ilp::core::printf_number("%.3g", options.max_lp_entries) +
                        "): ask for fewer candidates (--candidates, or a luminaire mount) or fewer sensors");

    RequirementDesign out;
    std::vector<PlacedLight> best;
    bool have = false;
    SensorSet search_sensors = sensors;  // grows by the check sensors a round's design failed at
    size_t check_count = 0;
    const size_t rounds = std::max<size_t>(1, options.compliance_rounds + 1);
    const CandidatePool* final_pool = &pool;
    std::vector<size_t> reserve;  // the routes' other lit candidates (pool indices), for the GI re-solve
    if (options.method == "lumen-grid") {
        const SensorSet check = check_sampler(0);
        if (check.empty()) throw Error("solve_requirements: the check sensor set is empty");
        // With a GI estimator the grid's utilisation and its checks are interreflected light.
        RadianceEstimator& judge = options.gi_estimator ? *options.gi_estimator : estimator;
        best = lumen_grid(goal, pool, sensors, check, judge, rounds, out.notes, out.rounds);
        have = true;
        out.gi = options.gi_estimator != nullptr;
        check_count = check.size();
        out.search = check_compliance(goal, sensors, pool_illuminance(pool, best));
        out.check = check_compliance(goal, check, check_illuminance(pool, best, check, judge));
    } else if (options.method != "lp") {
        throw Error("solve_requirements: unknown method '" + options.method + "' (expected lp or lumen-grid)");
    } else if (options.positions != "best" && options.positions != "elimination" && options.positions != "coverage") {
        throw Error("solve_requirements: unknown positions '" + options.positions +
                    "' (expected best, elimination or coverage)");
    }
    // One route of the LP search with its own compliance rounds (its own tightening, bound rows
    // and columns): the elimination over every candidate, or the coverage tree and cut search.
    struct RouteRun {
        RequirementRoute summary;
        CandidatePool pool;
        SensorSet search_sensors;
        std::vector<PlacedLight> best;
        ComplianceReport search, check;
        std::vector<std::string> notes;
        std::vector<size_t> support;
        size_t check_count = 0;
    };
    auto run_route = [&](bool coverage, RouteRun& run) {
        run.summary.name = coverage ? "coverage" : "elimination";
        run.search_sensors = sensors;
        std::vector<Tightening> tight(goal.regions.size());
        for (size_t round = 0; round < rounds; ++round) {
            const std::vector<RegionLimits> limits = region_limits(goal, run.search_sensors, tight);
            const std::string tag = run.summary.name + " round " + std::to_string(round + 1) + ": ";
            SearchResult s = coverage ? coverage_search(run.pool, run.search_sensors, limits, options, max_count,
                                                        goal.seed + round)
                                      : search(run.pool, limits, options, max_count);
            bool whole_infeasible = false;
            if (coverage && round == 0 && (options.positions == "coverage" || !s.feasible)) {
                // The bound (and, when it fails, the refusal) is the LP over every candidate.
                const SearchResult whole = search(run.pool, limits, options, max_count);
                whole_infeasible = !whole.relaxation_feasible;
                if (!whole_infeasible) out.relaxation_power = whole.relaxation;
            }
            if (!s.feasible) {
                std::string why;
                if ((!coverage && !s.relaxation_feasible) || whole_infeasible) why = why_infeasible(goal, run.pool, limits);
                for (const std::string& n : s.notes)
                    if (n.rfind("relaxation:", 0) != 0) why += (why.empty() ? "" : "; ") + n;
                if (round == 0 && (!coverage || whole_infeasible))
                    throw Error(goal.source, 0, "the requirements cannot be met: " + why);
                if (round == 0 && options.positions == "coverage")
                    throw Error(goal.source, 0, "the coverage route found no design meeting the requirements: " + why);
                run.notes.push_back(tag + why + (round == 0 ? "" : " (with the tightened requirements); the previous "
                                                                     "round's design is kept"));
                break;
            }
            if (round == 0 && !coverage) out.relaxation_power = s.relaxation;
            for (const std::string& n : s.notes) run.notes.push_back(tag + n);
            std::vector<PlacedLight> placed;
            for (size_t k = 0; k < s.lights.size(); ++k) placed.push_back({s.lights[k], s.flux[k]});
            run.support = s.support;
            // A fresh check set every round: the one that judges a design never shaped it.
            const SensorSet check = check_sampler(round);
            if (check.empty()) throw Error("solve_requirements: the check sensor set is empty");
            run.best = placed;
            run.summary.found = true;
            run.summary.rounds = round + 1;
            run.check_count = check.size();
            const std::vector<Rgb> at_check = check_illuminance(run.pool, placed, check, estimator);
            std::vector<Rgb> at_search = pool_illuminance(run.pool, placed);
            at_search.resize(sensors.size());  // the goal's own sensors come first; the added ones are the checks'
            run.search = check_compliance(goal, sensors, at_search);
            run.check = check_compliance(goal, check, at_check);
            if (run.check.compliant || round + 1 == rounds) break;
            const size_t added =
                tighten_after_check(goal, check, at_check, run.check, options.tighten_margin, tight, run.search_sensors);
            std::string failing;
            for (const RegionCompliance& c : run.check.regions)
                if (!c.compliant) failing += (failing.empty() ? " (" : "; ") + c.name + ": " + c.failure;
            if (!failing.empty()) failing += ")";
            run.notes.push_back(tag + ::ilp::core::printf_number("%.1f", pool_power(run.pool, placed)) +
                                (pool.watts_known ? " W" : "") + " not compliant at " + std::to_string(check.size()) +
                                " check sensors" + failing + "; " + std::to_string(added) + " of them join the search");
            if (added > 0) {
                const auto tp = Clock::now();
                pool_columns(run.pool, run.search_sensors, estimator, contribution, progress);
                pool_s += std::chrono::duration<double>(Clock::now() - tp).count();
            }
        }
        run.summary.compliant = run.summary.found && run.check.compliant;
        run.summary.lights = run.best.size();
        run.summary.power = pool_power(run.pool, run.best);
    };
    std::vector<RouteRun> runs;
    if (options.method == "lp") {
        if (options.positions != "coverage") {
            runs.emplace_back();
            runs.back().pool = pool;
            run_route(false, runs.back());
        }
        if (options.positions != "elimination") {
            runs.emplace_back();
            runs.back().pool = pool;
            run_route(true, runs.back());
        }
        // The compliant design with the least power (then the fewest lights); where none complies,
        // the one failing the fewest regions (an under-lit design is cheap), then the least power.
        auto failing_regions = [](const ComplianceReport& c) {
            size_t n = 0;
            for (const RegionCompliance& g : c.regions) n += !g.compliant;
            return n;
        };
        size_t pick = runs.size();
        for (size_t k = 0; k < runs.size(); ++k) {
            const RequirementRoute& c = runs[k].summary;
            if (!c.found) continue;
            if (pick == runs.size()) {
                pick = k;
                continue;
            }
            const RequirementRoute& b = runs[pick].summary;
            const size_t fc = failing_regions(runs[k].check), fb = failing_regions(runs[pick].check);
            if (c.compliant != b.compliant ? c.compliant
                : fc != fb                 ? fc < fb
                                           : (c.power < b.power * (1 - 1e-6) ||
                                              (c.power <= b.power * (1 + 1e-6) && c.lights < b.lights)))
                pick = k;
        }
        for (RouteRun& r : runs) {
            out.routes.push_back(r.summary);
            for (std::string& n : r.notes) out.notes.push_back(std::move(n));
        }
        if (pick < runs.size()) {
            RouteRun& r = runs[pick];
            out.positions = r.summary.name;
            if (runs.size() > 1) {
                std::string cmp;
                for (const RouteRun& x : runs)
                    cmp += (cmp.empty() ? "" : "; ") + x.summary.name + " " +
                           (x.summary.found ? std::to_string(x.summary.lights) + " lights " +
                                                  ::ilp::core::printf_number("%.1f", x.summary.power) +
                                                  (pool.watts_known ? " W" : "") +
                                                  (x.summary.compliant ? " compliant" : " NOT compliant")
                                            : std::string("no design"));
                out.notes.push_back("positions: " + cmp + "; kept " + r.summary.name);
            }
            best = r.best;
            have = true;
            out.search = r.search;
            out.check = r.check;
            out.rounds = r.summary.rounds;
            check_count = r.check_count;
            pool = std::move(r.pool);
            search_sensors = std::move(r.search_sensors);
            for (const RouteRun& x : runs)
                for (size_t j : x.support) reserve.push_back(j);
            std::sort(reserve.begin(), reserve.end());
            reserve.erase(std::unique(reserve.begin(), reserve.end()), reserve.end());
            std::vector<size_t> in_design;
            for (const PlacedLight& l : best) in_design.push_back(l.index);
            std::sort(in_design.begin(), in_design.end());
            std::vector<size_t> rest;
            std::set_difference(reserve.begin(), reserve.end(), in_design.begin(), in_design.end(), std::back_inserter(rest));
            reserve = std::move(rest);
        }
    }
    if (!have) throw Error("solve_requirements: no design was found");
    // Interreflection: the direct design's lights re-solved and judged with the GI estimator.
    CandidatePool gi_pool;
    double gi_s = 0;
    if (options.gi_estimator && options.method == "lp") {
        const auto tg = Clock::now();
        out.direct_check = out.check;
        out.direct_power = pool_power(pool, best);
        out.direct_lights = best.size();
        best = gi_resolve(goal, pool, best, sensors, search_sensors, check_sampler, out.rounds, *options.gi_estimator,
                          options, out, gi_pool, reserve);
        final_pool = &gi_pool;
        check_count = out.check.sensors;
        gi_s = std::chrono::duration<double>(Clock::now() - tg).count();
    }
    out.design = pool_design(goal, *final_pool, best);
    {
        // The relative L2 error against the sensors' targets (Em / MF; 0 in dark regions), the
        // number every design quotes; a requirements design is judged by its compliance instead.
        const std::vector<Rgb> e = pool_illuminance(*final_pool, best);  // the first sensors are `sensors`
        double num = 0, den = 0;
        for (size_t i = 0; i < sensors.size(); ++i) {
            const double y = sensors[i].target.r, d = double(e[i].r) - y;
            num += d * d;
            den += y * y;
        }
        out.design.error = den > 0 ? 100.0 * std::sqrt(num / den) : 0.0;
    }
    out.power = pool_power(*final_pool, best);
    if (options.method == "lumen-grid") out.relaxation_power = 0;
    out.design.sensor_count = sensors.size();
    out.design.candidate_count = pool.size();
    out.design.estimator = estimator.info().name;
    out.design.method = options.method == "lp" ? "requirements-lp" : "lumen-grid";
    out.design.options.emplace_back("requirements_rounds", std::to_string(out.rounds));
    if (!out.positions.empty()) out.design.options.emplace_back("requirements_positions", out.positions);
    out.design.options.emplace_back("check_sensors", std::to_string(check_count));
    const double total_s = std::chrono::duration<double>(Clock::now() - t0).count();
    out.design.timings.push_back({"candidate columns", pool_s});
    out.design.timings.push_back({"requirements search", total_s - pool_s - gi_s});
    if (out.gi && options.method == "lp") out.design.timings.push_back({"gi re-solve", gi_s});
    out.design.timings.push_back({"total", total_s});
    return out;
}

}  // namespace ilp
