// The coverage route of a requirements solve (requirement_search.hpp): candidate sets of
// positions from the coverage method's light tree, judged and closed by the flux LP.
//
//  1. The penalty: the coverage least-squares problem with each lit region's sensors aiming at
//     its (tightened) maintained mean Em / MF and a dark region's at 0; its NNLS over every
//     candidate is P_initial and its light tree (light_tree.hpp) gives one configuration per
//     light count.
//  2. Each tree level is closed by the flux LP at its positions: its installed power, or
//     infeasible. The level with the least power is the start of the cut search.
//  3. The cut search at that count judges cuts by the LP's power, not by the L2 error: the
//     annealing mutation of the coverage method (drop a random light, put one of the best
//     complements of the remaining lights' positive residual in its place), Metropolis
//     acceptance on the relative power, an infeasible cut never accepted.
//  4. The best cut found is closed by the same search as the elimination route (requirements_
//     solve.cpp) over its lights only: flux_min, max_count, and lights dropped while the power
//     stays within count_tolerance of the cut's LP.
// Only the solver's interfaces are used (least-squares system, complement search, tree, fits).
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "core/number_text.hpp"
#include "requirements/requirement_search.hpp"
#include "solver/bounded_nnls.hpp"
#include "solver/complement_search.hpp"
#include "solver/initial_configuration.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/light_configuration.hpp"
#include "solver/light_tree.hpp"
#include "random/random.hpp"

namespace ilp::requirements {

SearchResult coverage_search(const CandidatePool& pool, const SensorSet& search_sensors,
                             const std::vector<RegionLimits>& limits, const RequirementOptions& options,
                             const std::vector<size_t>& max_count, uint64_t seed) {
    SearchResult out;
    const size_t ns = pool.sensors;
    if (search_sensors.size() != ns || pool.size() == 0) {
        out.notes.push_back("coverage: the pool's columns do not match the search sensors");
        return out;
    }
    // 1. The penalty's targets: the tightened maintained mean of a lit region, 0 in a region
    // that asks only a maximum (a dark region); sensors of other regions and bound rows
    // (weight 0) do not count.
    SensorSet ls = search_sensors;
    std::vector<char> counted(ns, 0);
    for (size_t r = 0; r < limits.size(); ++r) {
        const bool lit = limits[r].mean_min > 0;
        const bool dark = !lit && std::isfinite(limits[r].max);
        if (!lit && !dark) continue;
        for (uint32_t i : limits[r].sensors) {
            ls[i].target = Rgb(float(lit ? limits[r].mean_min : 0.0));
            counted[i] = 1;
        }
    }
    for (size_t i = 0; i < ns; ++i)
        if (!counted[i]) ls[i].weight = 0;
    ContributionMatrix m(pool.size(), ns);
    for (size_t j = 0; j < pool.size(); ++j) {
        const float* c = pool.column(j);
        float* d = m.column(j);
        for (size_t i = 0; i < ns; ++i) d[3 * i] = d[3 * i + 1] = d[3 * i + 2] = c[i];
    }
    solver::LeastSquaresSystem system(m, ls, 0);
    const solver::LightConfiguration initial = solver::initial_configuration(system, 1e-3);
    if (initial.lights.empty()) {
        out.notes.push_back("coverage: NNLS over every candidate lights none");
        return out;
    }
    solver::ComplementSearchOptions so;
    if (pool.size() >= 3000 && 3 * ns >= 512) so.prefilter_dims = 128;
    solver::ComplementSearch complements(system, so);

    // 2. Every level closed by the LP (memoised by the sorted set: the annealing revisits cuts).
    std::map<std::vector<uint32_t>, double> memo;
    size_t lps = 0;
    double lp_entries = 0;  // sum over the LPs solved of lights x sensors: the cut search's budget
    auto power_of = [&](std::vector<uint32_t> set) -> double {
        std::sort(set.begin(), set.end());
        auto it = memo.find(set);
        if (it != memo.end()) return it->second;
        const FluxSolution s = solve_flux_lp(subproblem(pool, std::vector<size_t>(set.begin(), set.end()), limits));
        ++lps;
        lp_entries += double(set.size()) * double(ns);
        const double power = s.feasible ? s.objective : std::numeric_limits<double>::infinity();
        memo.emplace(std::move(set), power);
        return power;
    };
    // The penalty knows no flux_max: P_initial may light too few positions for the LP at their
    // rated output. It grows by the best complements of its residual at rated output (each
    // light's factor held to its flux_max), an eighth more at a time
    // (one query and one fit per step), until the LP at its positions meets the requirements,
    // up to 2 |P_initial| (and 600) lights; the tree is built from that.
    auto rated_fit = [&](const std::vector<uint32_t>& set) {
        const size_t n = set.size();
        system.ensure_gram(set);
        std::vector<double> g(n * n), b(n), upper(n), x(n, 0.0);
        for (size_t p = 0; p < n; ++p) {
            for (size_t q = 0; q < n; ++q) g[q * n + p] = system.gram(set[p], set[q])[0];
            b[p] = system.b(set[p])[0];
            upper[p] = pool.kinds[pool.kind[set[p]]].flux_max;
        }
        solver::bounded_nnls_gram(g.data(), b.data(), upper.data(), n, x.data(), 1e-10, std::sqrt(system.yy()[0]));
        std::vector<solver::Rgb3> a(n);
        for (size_t p = 0; p < n; ++p) a[p] = {x[p], x[p], x[p]};
        return a;
    };
    solver::LightConfiguration grown_initial = initial;
    size_t grown = 0;
    // (The tree costs O(k^3) in its k lights: at 1,900 it takes minutes.)
    const size_t grow_limit = std::min({pool.size(), std::max<size_t>(2 * initial.lights.size(), 16), size_t(600)});
    while (!std::isfinite(power_of(grown_initial.lights)) && grown_initial.lights.size() < grow_limit) {
        const size_t n = grown_initial.lights.size();
        const size_t add = std::min(grow_limit, std::max(n + 1, (9 * n + 7) / 8)) - n;
        std::vector<uint32_t> exclude = grown_initial.lights;
        std::sort(exclude.begin(), exclude.end());
        // The residual of the penalty's fit with every light within its rated flux (bounded least
        // squares): where the unbounded fit leans on more light than a fixture gives, that is
        // what is missing.
        const std::vector<uint32_t> more =
            complements.query(system.residual(grown_initial.lights, rated_fit(grown_initial.lights)), add, exclude);
        if (more.empty()) break;
        std::vector<uint32_t> lights = grown_initial.lights;
        lights.insert(lights.end(), more.begin(), more.end());
        grown += more.size();
        grown_initial = solver::fit_configuration(system, lights, &grown_initial);
    }
    // A small region the penalty's residual hardly sees (a table top beside a floor) may still
    // be out of reach of every light grown: per region that cannot reach its mean with these
    // lights alone, the 8 candidates with the most light on it per watt join, a few times.
    for (int pass = 0; pass < 4 && !std::isfinite(power_of(grown_initial.lights)); ++pass) {
        const FluxProblem p =
            subproblem(pool, std::vector<size_t>(grown_initial.lights.begin(), grown_initial.lights.end()), limits);
        std::vector<uint32_t> in = grown_initial.lights;
        std::sort(in.begin(), in.end());
        std::vector<uint32_t> lights = grown_initial.lights;
        for (size_t r = 0; r < limits.size(); ++r) {
            if (!(limits[r].mean_min > 0) || limits[r].sensors.empty()) continue;
            FluxProblem alone = p;
            for (size_t t = 0; t < alone.regions.size(); ++t)
                if (t != r) alone.regions[t] = RegionLimits{};
            alone.regions[r].uniformity = 0;
            if (max_region_mean(alone, r) >= limits[r].mean_min) continue;
            std::vector<std::pair<double, uint32_t>> rank;
            for (size_t j = 0; j < pool.size(); ++j) {
                if (std::binary_search(in.begin(), in.end(), uint32_t(j))) continue;
                double v = 0;
                for (uint32_t i : limits[r].sensors) v += double(pool.column(j)[i]);
                if (v > 0) rank.emplace_back(-v * pool.kinds[pool.kind[j]].flux_max / pool.kinds[pool.kind[j]].cost_per_flux, uint32_t(j));
            }
            std::sort(rank.begin(), rank.end());
            for (size_t k = 0; k < std::min<size_t>(8, rank.size()); ++k) {
                lights.push_back(rank[k].second);
                ++grown;
            }
        }
        if (lights.size() == grown_initial.lights.size()) break;
        std::sort(lights.begin(), lights.end());
        lights.erase(std::unique(lights.begin(), lights.end()), lights.end());
        grown_initial = solver::fit_configuration(system, lights, &grown_initial);
    }
    const std::vector<solver::LightConfiguration> levels = solver::build_light_tree(system, complements, grown_initial);
    // The count: the tree traversed from its top (the most lights, the least power) down, each
    // level closed by the LP; the fewest lights whose power stays within count_tolerance of the
    // least seen. Below a level whose power passes 4 count_tolerance (or that is infeasible) the
    // power only rises: the traversal stops there.
    std::vector<double> level_power_of(levels.size(), std::numeric_limits<double>::infinity());
    double least = std::numeric_limits<double>::infinity();
    const double tol = std::max(0.0, options.count_tolerance);
    size_t closed = 0;
    for (size_t k = levels.size(); k-- > 0;) {
        const double pw = power_of(levels[k].lights);
        ++closed;
        level_power_of[k] = pw;
        if (!std::isfinite(pw) || (std::isfinite(least) && pw > least * (1 + 4 * tol) + 1e-12)) break;
        least = std::min(least, pw);
    }
    size_t best_level = levels.size();
    double best_power = least;
    for (size_t k = 0; k < levels.size() && best_level == levels.size(); ++k)
        if (std::isfinite(level_power_of[k]) && level_power_of[k] <= least * (1 + tol) + 1e-12) {
            best_level = k;
            best_power = level_power_of[k];
        }
    out.notes.push_back("coverage: |P_initial| = " + std::to_string(initial.lights.size()) +
                        (grown > 0 ? " grown by " + std::to_string(grown) + " complements" : std::string()) + ", " +
                        std::to_string(levels.size()) + " tree levels, " + std::to_string(closed) +
                        " closed by the LP from the top");
    if (best_level == levels.size()) {
        out.notes.push_back("coverage: no tree level meets the requirements at its positions");
        return out;
    }
    const double level_power = best_power;

    // 3. The cut search at that count, judged by the LP's power.
    std::vector<uint32_t> current = levels[best_level].lights, best = current;
    double current_power = best_power;
    solver::LightConfiguration fit = solver::fit_configuration(system, current);
    const size_t k = current.size();
    random::Random rng(seed * 0x9E3779B97F4A7C15ull + k);
    const double t0 = 0.02, t1 = 0.0002;  // of the starting power: early a 2 % worse cut is taken with 1/e
    const size_t iterations = k > 1 ? options.coverage_iterations : 0;
    size_t since_best = 0, accepted = 0;
    for (size_t it = 0; it < iterations && lp_entries < options.coverage_lp_budget; ++it) {
        const double temperature =
            level_power * t0 * std::pow(t1 / t0, double(it) / double(std::max<size_t>(1, iterations - 1)));
        const size_t drop = size_t(rng.below(k));
        std::vector<uint32_t> rest;
        rest.reserve(k);
        for (size_t p = 0; p < k; ++p)
            if (p != drop) rest.push_back(current[p]);
        const solver::LightConfiguration rest_fit = solver::fit_configuration(system, rest, &fit);
        std::vector<uint32_t> exclude = current;
        std::sort(exclude.begin(), exclude.end());
        const std::vector<uint32_t> top =
            complements.query(system.residual(rest_fit.lights, rest_fit.a), options.coverage_mutations, exclude);
        const double u = rng.uniform();  // drawn every time: the stream does not depend on the outcome
        if (!top.empty()) {
            std::vector<uint32_t> next = rest;
            next.push_back(top[size_t(rng.below(top.size()))]);
            const double pw = power_of(next);
            if (std::isfinite(pw) && (pw <= current_power || u < std::exp(-(pw - current_power) / temperature))) {
                current = next;
                current_power = pw;
                fit = solver::fit_configuration(system, current, &rest_fit);
                ++accepted;
            }
        }
        if (current_power < best_power * (1 - 1e-9)) {
            best_power = current_power;
            best = current;
            since_best = 0;
        } else if (++since_best >= options.coverage_patience) {
            break;
        }
    }
    out.notes.push_back("coverage: the tree's count " + std::to_string(k) + " lights, " +
                        ::ilp::core::printf_number("%.1f", level_power) + " at its positions; the cut search by "
                        "LP power: " + ::ilp::core::printf_number("%.1f", best_power) + " (" +
                        std::to_string(lps) + " LPs in all" +
                        (lp_entries >= options.coverage_lp_budget ? ", stopped by its LP budget" : "") + ")");

    // 4. Closed by the elimination's search over the cut's lights.
    std::vector<size_t> chosen(best.begin(), best.end());
    std::sort(chosen.begin(), chosen.end());
    const CandidatePool sub = subpool(pool, chosen);
    SearchResult s = search(sub, limits, options, max_count);
    for (const std::string& n : s.notes)
        if (n.rfind("relaxation:", 0) != 0) out.notes.push_back("coverage: " + n);
    if (!s.feasible) return out;
    out.feasible = true;
    out.relaxation_feasible = true;
    out.relaxation = s.relaxation;
    out.power = s.power;
    out.flux = s.flux;
    out.support = chosen;
    for (size_t j : s.lights) out.lights.push_back(chosen[j]);
    return out;
}

}  // namespace ilp::requirements
