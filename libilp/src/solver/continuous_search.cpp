#include "solver/continuous_search.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace ilp::solver {

namespace {

// y - sum_l a_l c_l, interleaved, accumulated in double.
std::vector<float> residual_of(const LeastSquaresSystem& sys, const PlacedLights& lights, const std::vector<Rgb3>& a) {
    const size_t n3 = sys.n3();
    std::vector<float> r(n3);
    const std::vector<float>& y = sys.target();
    for (size_t e = 0; e < n3; ++e) {
        double v = y[e];
        for (size_t l = 0; l < lights.size(); ++l) v -= a[l][e % 3] * double(lights.column[l][e]);
        r[e] = float(v);
    }
    return r;
}

// Grid candidates still in use (sorted), so a complement query does not return them again.
std::vector<uint32_t> on_grid(const PlacedLights& lights) {
    std::vector<uint32_t> out;
    for (int64_t c : lights.candidate)
        if (c >= 0) out.push_back(uint32_t(c));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

PlacedLights without(PlacedLights lights, size_t l) {
    lights.erase(l);
    return lights;
}

}  // namespace

ContinuousSearchResult continuous_search(LeastSquaresSystem& system, const ComplementSearch& search,
                                         const CandidateSet& candidates, RadianceEstimator& estimator,
                                         RefineResult start, const ContinuousSearchOptions& options,
                                         const Progress& progress) {
    ContinuousSearchResult out;
    out.refined = std::move(start);
    RefineResult& cur = out.refined;
    if (cur.placed.size() == 0) return out;
    const size_t budget = options.max_trials > 0 ? options.max_trials : 4 * cur.placed.size() + 16;
    const size_t n3 = system.n3();
    auto grid_light = [&](uint32_t j) { return std::vector<float>(system.column(j), system.column(j) + n3); };
    auto trial = [&](PlacedLights p) {
        ++out.trials;
        progress.report("refine", std::min(1.0, double(out.trials) / double(budget)));
        return refine_placed(system, candidates, estimator, std::move(p), options.trial);
    };
    // Prunes are measured against the best error reached, so a chain of them cannot drift up
    // by more than min_gain in all.
    double best_seen = cur.error;
    bool changed_any = false;
    while (out.trials < budget) {
        const size_t k = cur.placed.size();
        const std::vector<double> removal = removal_errors(system, cur.placed);
        std::vector<size_t> order(k);
        for (size_t l = 0; l < k; ++l) order[l] = l;
        std::stable_sort(order.begin(), order.end(), [&](size_t p, size_t q) { return removal[p] < removal[q]; });
        bool changed = false;
        auto accept = [&](RefineResult t, size_t& counter) {
            cur = std::move(t);
            best_seen = std::min(best_seen, cur.error);
            ++counter;
            changed = changed_any = true;
        };

        if (!options.fixed_count && k > 1) {
            RefineResult t = trial(without(cur.placed, order[0]));
            if (t.error <= best_seen + options.min_gain) accept(std::move(t), out.pruned);
        }
        // Grow. The best k + 1 trial is kept even when it does not earn its light: dropping its
        // least needed light then is a relocation (add where light is missing, refine, drop what
        // became redundant), the one move that also fixes a light in the wrong room.
        RefineResult grown;
        bool have_grown = false;
        if (!changed && (options.max_lights == 0 || k < options.max_lights)) {
            const std::vector<uint32_t> top =
                search.query(residual_of(system, cur.placed, cur.flux), options.complements, on_grid(cur.placed));
            for (size_t g = 0; g < top.size() && g < (options.fixed_count ? 1 : top.size()); ++g) {
                if (out.trials >= budget) break;
                PlacedLights p = cur.placed;
                p.add(candidates.positions()[top[g]], top[g], grid_light(top[g]));
                RefineResult t = trial(std::move(p));
                if (!options.fixed_count && t.error <= (1 - options.eps_improv) * cur.error &&
                    cur.error - t.error >= options.min_gain) {
                    accept(std::move(t), out.grown);
                    break;
                }
                if (!have_grown || t.error < grown.error) {
                    grown = std::move(t);
                    have_grown = true;
                }
            }
        }
        if (!changed && have_grown && grown.placed.size() > k && out.trials < budget) {
            const std::vector<double> drop = removal_errors(system, grown.placed);
            const size_t l = size_t(std::min_element(drop.begin(), drop.end()) - drop.begin());
            RefineResult t = trial(without(grown.placed, l));
            if (t.placed.size() <= k && t.error < cur.error * (1 - options.min_relocation_gain))
                accept(std::move(t), out.relocated);
        }
        if (!changed && out.trials < budget) {
            // Every light's best swaps, ranked by the error they give before any refinement
            // (the other lights stay where they are, so this costs no estimator call); only the
            // most promising are refined.
            struct Swap {
                double predicted;
                size_t light;
                uint32_t candidate;
            };
            std::vector<Swap> swaps;
            for (size_t l = 0; l < k; ++l) {
                PlacedLights rest = without(cur.placed, l);
                std::vector<Rgb3> a;
                fit_placed(system, rest, a);
                for (uint32_t j : search.query(residual_of(system, rest, a), options.complements, on_grid(cur.placed))) {
                    rest.add(candidates.positions()[j], j, grid_light(j));
                    swaps.push_back({fit_placed(system, rest, a), l, j});
                    rest.erase(rest.size() - 1);
                }
            }
            // ... and the other way round: add where light is missing, then drop whichever light
            // is then least needed (the removal above mostly refills the hole it made).
            for (uint32_t j : search.query(residual_of(system, cur.placed, cur.flux), options.complements,
                                           on_grid(cur.placed))) {
                PlacedLights more = cur.placed;
                more.add(candidates.positions()[j], j, grid_light(j));
                const std::vector<double> drop = removal_errors(system, more);
                for (size_t l = 0; l < k; ++l) swaps.push_back({drop[l], l, j});
            }
            std::stable_sort(swaps.begin(), swaps.end(),
                             [](const Swap& x, const Swap& y) { return x.predicted < y.predicted; });
            for (size_t s = 0; s < std::min(options.relocations, swaps.size()) && out.trials < budget; ++s) {
                PlacedLights p = without(cur.placed, swaps[s].light);
                p.add(candidates.positions()[swaps[s].candidate], swaps[s].candidate, grid_light(swaps[s].candidate));
                RefineResult t = trial(std::move(p));
                if (t.error < cur.error * (1 - options.min_relocation_gain)) {
                    accept(std::move(t), out.relocated);
                    break;
                }
            }
        }
        if (!changed) break;
    }
    if (changed_any) {
        RefineResult f = refine_placed(system, candidates, estimator, cur.placed, options.final_refine);
        if (f.error <= cur.error) cur = std::move(f);
    }
    return out;
}

}  // namespace ilp::solver
